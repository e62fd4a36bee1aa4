// Runs an async function for the latest arguments only: at most one call in flight; calls
// made meanwhile collapse into one pending call with the newest arguments. A slider
// dragged fast makes a few requests, never a queue, and the last position always wins.
export function latestOnly(fn) {
  let running = false;
  let pending = null;  // {args}
  let seq = 0;

  async function run(args) {
    running = true;
    try {
      await fn(...args);
    } catch {
      // the caller's fn reports its own errors
    } finally {
      running = false;
      if (pending) {
        const next = pending;
        pending = null;
        run(next.args);
      }
    }
  }

  const call = (...args) => {
    ++seq;
    if (running) pending = { args };
    else run(args);
  };
  call.idle = () => !running && !pending;
  call.calls = () => seq;
  return call;
}
