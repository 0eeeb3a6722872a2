// The address hash edited on an open page (typed, pasted, a link followed): the page takes the
// new choices as it would on opening, without reloading the data.

import { checkOptions } from '../panels/method.js';
import { page, readUrl } from './state.js';
import { guarded } from './status.js';

/**
 * Follows `hashchange`: reads the choices, checks the model options, refills the panels, rebuilds
 * the model (which reruns the new person), and opens the tab; `ctx` is the panels' (panels.js),
 * `playback` the view's clock. The page writes its own hash with replaceState, which fires no
 * `hashchange`, so only outside edits arrive here.
 */
export function followHash(ctx, playback) {
  window.addEventListener('hashchange', () => {
    const view = page.view;
    readUrl();
    checkOptions();
    playback.setSpeed(page.speed);
    ctx.refreshChoices();
    ctx.rebuild();
    if (!page.selected && page.view !== 'blend') guarded('new person', ctx.panels.person.run);
    const next = page.view;
    page.view = view;
    if (next !== view && next !== 'grid') ctx.selectTab(next);
  });
}
