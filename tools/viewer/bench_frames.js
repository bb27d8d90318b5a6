// Frame rate of the HTML viewer while orbiting, in headless Chromium
// (playwright-core from the viewer's npm packages): loads PAGE.html
// offline, draws the whole cloud once, then drags the view around it in
// `frames` steps (each drawn and finished) and prints one JSON line:
// {"load_s", "points", "full_frame_ms", "moving_frame_ms", "moving_fps",
//  "moving_points"} (the last three once the level of detail settled).
// Usage: NODE_PATH=BUILD/viewer/node_modules node bench_frames.js CHROMIUM
//        PAGE.html [FRAMES]
'use strict';
const {openOfflinePage} = require('./headless_chromium.js');

async function main() {
  const [executable, page_path, frames_arg] = process.argv.slice(2);
  const frames = Number(frames_arg || 60);
  const {browser, page} =
      await openOfflinePage(executable, {width: 1280, height: 800});
  try {
    const start = Date.now();
    await page.goto('file://' + page_path);
    await page.waitForFunction(
        () => window.vantageViewer && window.vantageViewer.ready, null,
        {timeout: 120000});
    const load_s = (Date.now() - start) / 1000;
    // A drag of `frames` steps around the scene: the first half lets the
    // level of detail settle, the second half is timed.
    const result = await page.evaluate((n) => {
      const v = window.vantageViewer;
      const still = v.orbitEnd();
      let ms = 0;
      let points = 0;
      for (let i = 0; i < n; ++i) {
        const step = v.orbitStep(2 * Math.PI / n);
        if (i >= n / 2) {
          ms += step.ms;
          points = step.points;
        }
      }
      v.orbitEnd();
      return {
        total: v.pointsShown,
        still_ms: still.ms,
        moving_ms: ms / (n - Math.ceil(n / 2)),
        moving_points: points
      };
    }, frames);
    console.log(JSON.stringify({
      load_s,
      points: result.total,
      full_frame_ms: result.still_ms,
      moving_frame_ms: result.moving_ms,
      moving_fps: 1000 / result.moving_ms,
      moving_points: result.moving_points,
    }));
  } finally {
    await browser.close();
  }
}

main().catch((e) => {
  console.error('bench-viewer: ' + String(e));
  process.exit(1);
});
