// Headless Debian Chromium through playwright-core (never a downloaded browser).

import { chromium } from 'playwright-core';

export const CHROMIUM = process.env.CHROMIUM || '/usr/bin/chromium';

/**
 * Launches headless Chromium; resolves to `{ browser, close() }`. playwright-core gives every
 * launch a fresh temporary profile (it refuses an explicit --user-data-dir with launch()).
 */
export async function launch() {
  const browser = await chromium.launch({
    executablePath: CHROMIUM,
    headless: true,
    args: [
      '--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking',
      '--disable-component-update', '--disable-sync', '--disable-quic', '--no-first-run',
      '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist',
    ],
  });
  return { browser, close: () => browser.close() };
}
