// Work the page starts by itself on workers (the identity curve) pauses while a large dropped
// file is read: on two cores, a third busy thread beside the parsing worker and the drawing makes
// the figures stall (docs/benchmarks.md). Such a job pauses between two of its steps and goes on
// afterwards, nothing lost.

/** Jobs started and not finished: `{ pause, resume }` each. */
const running = new Set();
/** While a large file is read: the jobs paused and the start functions held back; else null. */
let held = null;

/** How long (ms) holding waits at most for a job to say it has paused. */
const PAUSE_WAIT = 2000;

/**
 * Runs a background job now, or once no large file is being read. `start(finished)` starts it
 * and returns `{ pause, resume }`: `pause()` resolves once the job computes no more (or has
 * finished), `resume()` lets it go on. The job calls `finished()` when it is done.
 */
export function runInBackground(start) {
  if (held) {
    held.starts.push(start);
    return;
  }
  let job = null;
  let done = false;
  const finished = () => {
    done = true;
    if (job) running.delete(job);
  };
  job = start(finished);
  if (!done) running.add(job);
}

/**
 * Pauses the background jobs (and holds back new ones); resolves, once they have paused, to a
 * function that lets them go on.
 */
export async function holdBackground() {
  if (held) return () => {};
  held = { jobs: [...running], starts: [] };
  const jobs = held.jobs;
  const wait = new Promise((r) => setTimeout(r, PAUSE_WAIT));
  await Promise.race([Promise.all(jobs.map((j) => j.pause())), wait]);
  return () => {
    const { starts } = held;
    held = null;
    for (const job of jobs) if (running.has(job)) job.resume();
    starts.forEach(runInBackground);
  };
}

/** The background jobs running, and those paused or held back, by number (for the page tests). */
export function backgroundJobs() {
  const pausedJobs = held ? held.jobs.filter((j) => running.has(j)).length : 0;
  return { running: running.size - pausedJobs, paused: pausedJobs + (held?.starts.length ?? 0) };
}
