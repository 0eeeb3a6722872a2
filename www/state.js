// Shareable page state in the URL hash: #person=old&observed=walk,run&method=plain&ridge=0.1

/** Keys kept in the URL and their defaults (strings; lists are comma-joined). */
export const DEFAULTS = {
  person: '',        // held-out person / style of the data ('' = none; a dropped walk is not kept)
  observed: 'walk',  // observed actions of the new person
  method: 'best',    // model method name (engine's Method names)
  ranks: '',         // "person,action" ranks ('' = the method's)
  ridge: '',         // relative ridge strength ('' = the method's)
  mirror: 'on',      // mirror prior: an observed walk-left gives the walk-right (on | off)
  blend: '',         // "styleA,styleB,t"
  view: 'grid',      // grid, or the open tab (person, recognize, action, blend, method, plots, data)
  speed: '1',
};

/** Reads the state from `location.hash`, unknown keys ignored, missing ones defaulted. */
export function readState(hash = location.hash) {
  const params = new URLSearchParams(hash.replace(/^#/, ''));
  const state = { ...DEFAULTS };
  for (const key of Object.keys(DEFAULTS)) {
    const value = params.get(key);
    if (value !== null) state[key] = value;
  }
  return state;
}

/** Writes the state into the URL hash (defaults left out) without adding a history entry. */
export function writeState(state) {
  const params = new URLSearchParams();
  for (const [key, def] of Object.entries(DEFAULTS)) {
    const value = state[key] ?? def;
    if (String(value) !== def) params.set(key, String(value));
  }
  const hash = params.toString();
  const url = `${location.pathname}${location.search}${hash ? `#${hash}` : ''}`;
  if (url !== `${location.pathname}${location.search}${location.hash}`) history.replaceState(null, '', url);
}

/** Splits a comma list, dropping empty items. */
export const list = (value) => String(value || '').split(',').map((s) => s.trim()).filter(Boolean);
