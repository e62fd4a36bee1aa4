// A cold page load over an emulated tunnel (CDP Network.emulateNetworkConditions), shared
// by the e2e test (run.mjs) and the benchmark (bench_tunnel.mjs): when the robot's first
// pixels appeared, when the page was ready, and the bytes of every resource.

export const TUNNEL = { latency: 80, downloadThroughput: 5e6 / 8, uploadThroughput: 5e6 / 8 };  // 5 Mbit/s, 80 ms

// In the page from its first script on: every 50 ms, when a new frame was drawn, a quarter-size copy of the 3D view
// with its time and the camera it was drawn with, until the page is ready.
export const SAMPLER = `(() => {
  window.__samples = [];
  let seen = -1;
  const tick = () => {
    const c = document.querySelector('#viewport canvas');
    const v = window.throwmap?.viewer;
    // only frames not seen yet: a copy of the canvas costs a GPU readback
    if (c && c.width > 4 && v && v.lastInfo.frames !== seen) {
      seen = v.lastInfo.frames;
      const w = Math.max(1, c.width >> 2), h = Math.max(1, c.height >> 2);
      const t = document.createElement('canvas');
      t.width = w; t.height = h;
      const g = t.getContext('2d', { willReadFrequently: true });
      g.drawImage(c, 0, 0, w, h);
      window.__samples.push({ t: performance.now(), w, h, cam: v.cameraState().map((x) => x.toFixed(5)).join(), px: g.getImageData(0, 0, w, h).data });
    }
    if (document.body?.dataset.ready !== 'true') setTimeout(tick, 50);
  };
  setTimeout(tick, 20);
})()`;

// After ready: the robot's screen region (its bounds projected), the view without the
// robot as the background, and the first sample with the final camera whose robot
// region differs from that background. Samples with another camera count as "not
// drawn": the measure can only be late, never early.
export const ROBOT_PIXELS = () => {
  const app = window.throwmap;
  const v = app.viewer;
  const c = v.renderer.domElement;
  const s = window.__samples;
  const last = s[s.length - 1];
  const w = last.w, h = last.h;
  const box = app.robot.bounds();
  let x0 = Infinity, y0 = Infinity, x1 = -Infinity, y1 = -Infinity;
  for (let i = 0; i < 8; ++i) {
    const p = box.min.clone();
    if (i & 1) p.x = box.max.x; if (i & 2) p.y = box.max.y; if (i & 4) p.z = box.max.z;
    p.project(v.camera);
    const x = (p.x + 1) / 2 * w, y = (1 - p.y) / 2 * h;
    x0 = Math.min(x0, x); x1 = Math.max(x1, x); y0 = Math.min(y0, y); y1 = Math.max(y1, y);
  }
  x0 = Math.max(0, Math.floor(x0)); y0 = Math.max(0, Math.floor(y0)); x1 = Math.min(w, Math.ceil(x1)); y1 = Math.min(h, Math.ceil(y1));
  app.robot.group.visible = false;
  v.renderer.render(v.scene, v.camera);
  const t = document.createElement('canvas');
  t.width = w; t.height = h;
  const g = t.getContext('2d', { willReadFrequently: true });
  g.drawImage(c, 0, 0, w, h);
  const ref = g.getImageData(0, 0, w, h).data;
  app.robot.group.visible = true;
  v.renderer.render(v.scene, v.camera);
  const cam = v.cameraState().map((x) => x.toFixed(5)).join();
  const area = Math.max(1, (x1 - x0) * (y1 - y0));
  let firstMs = null;
  for (const smp of s) {
    if (smp.cam !== cam || smp.w !== w || smp.h !== h) continue;
    let n = 0;
    for (let y = y0; y < y1; ++y) for (let x = x0; x < x1; ++x) {
      const k = 4 * (y * w + x);
      if (Math.abs(smp.px[k] - ref[k]) + Math.abs(smp.px[k + 1] - ref[k + 1]) + Math.abs(smp.px[k + 2] - ref[k + 2]) > 60) ++n;
    }
    if (n > Math.max(30, 0.05 * area)) { firstMs = smp.t; break; }
  }
  return { firstMs, firstDrawMs: app.timings.firstDraw, shellsMs: app.timings.shells, readyMs: app.timings.ready, samples: s.length, regionPx: area };
};


// browser: a playwright Browser; base: the page URL. acceptEncoding: 'identity' asks for
// uncompressed answers (the baseline). watch(page): hooks console-error checks.
export async function throttledLoad(browser, base, { viewport, watch, screenshot, acceptEncoding, link = TUNNEL } = {}) {
  const ctx = await browser.newContext({ viewport });
  try {
    const p = await ctx.newPage();
    watch?.(p);
    await p.addInitScript(SAMPLER);
    const cdp = await ctx.newCDPSession(p);
    await cdp.send('Network.enable');
    await cdp.send('Network.setCacheDisabled', { cacheDisabled: true });
    if (acceptEncoding) await cdp.send('Network.setExtraHTTPHeaders', { headers: { 'Accept-Encoding': acceptEncoding } });
    await cdp.send('Network.emulateNetworkConditions', { offline: false, ...link });
    await p.goto(base);
    await p.waitForFunction(() => document.body.dataset.ready, null, { timeout: 60000 });
    const state = await p.evaluate(() => document.body.dataset.ready);
    if (state !== 'true') throw new Error(`page did not start: ${await p.textContent('#status')}`);
    const r = await p.evaluate(ROBOT_PIXELS);
    const res = await p.evaluate(() => performance.getEntriesByType('resource').map((e) => ({
      url: e.name.replace(/^https?:\/\/[^/]+\//, ''), start: e.startTime, end: e.responseEnd,
      transfer: e.transferSize, encoded: e.encodedBodySize, decoded: e.decodedBodySize })));
    const sum = (f) => res.filter(f).reduce((a, e) => ({ transfer: a.transfer + e.transfer, decoded: a.decoded + e.decoded }), { transfer: 0, decoded: 0 });
    if (screenshot) await p.screenshot({ path: screenshot });
    return {
      link: `${(link.downloadThroughput * 8 / 1e6).toFixed(1)} Mbit/s, ${link.latency} ms (CDP Network.emulateNetworkConditions)`,
      accept_encoding: acceptEncoding ?? 'browser default',
      robot_pixels_ms: r.firstMs, first_draw_ms: r.firstDrawMs, shells_ms: r.shellsMs, ready_ms: r.readyMs, samples: r.samples, region_px: r.regionPx,
      bytes_robot_meshes: sum((e) => /api\/robot\/meshes/.test(e.url)),
      bytes_proxies: sum((e) => /meshes(\.bin)?\?set=collision/.test(e.url)),
      bytes_shells: sum((e) => /meshes(\.bin)?\?set=visual/.test(e.url)),
      bytes_page: sum((e) => !/api\//.test(e.url)),
      bytes_all: sum(() => true),
      resources: res,
    };
  } finally {
    await ctx.close();
  }
}
