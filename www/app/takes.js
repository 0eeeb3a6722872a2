// Which recording of a person × action is its primary take: the lowest take present (numbers
// compared as numbers, "2" before "10"; no take counts lowest; among equals the first listed).

/**
 * Returns the set of `items` that are the primary take of their person × action; `labelsOf(item)`
 * gives `{ person, action, take }` (by default the item itself, e.g. a manifest entry).
 */
export function primaryTakes(items, labelsOf = (item) => item) {
  const best = new Map();
  for (const item of items) {
    const { person, action } = labelsOf(item);
    const key = JSON.stringify([person ?? null, action ?? null]);
    const held = best.get(key);
    if (!held || compareTakes(labelsOf(item).take, labelsOf(held).take) < 0) best.set(key, item);
  }
  return new Set(best.values());
}

const compareTakes = (a, b) => String(a ?? '').localeCompare(String(b ?? ''), 'en', { numeric: true });
