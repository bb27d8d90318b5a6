// Opens a viewer page in headless Chromium, offline (through
// tools/viewer/headless_chromium.js), waits for its first frame, and writes
// a screenshot of the canvas alone (the control panel hidden). Prints one
// JSON line: {"ready": bool, "errors": [...]}; errors are console errors,
// page exceptions and any network request.
// With RESET.png, it then turns the view (as a drag would), says whether
// that changed the picture ("turned_changed"), presses "reset view" and
// writes a second screenshot there.
// Usage: NODE_PATH=BUILD/viewer/node_modules node viewer_check.js CHROMIUM
//        PAGE.html SHOT.png [RESET.png]
'use strict';
const path = require('path');
const {openOfflinePage} =
    require(path.join(__dirname, '../../../tools/viewer/headless_chromium.js'));

async function main() {
  const [executable, page_path, shot, reset_shot] = process.argv.slice(2);
  const errors = [];
  const {browser, page} =
      await openOfflinePage(executable, {width: 800, height: 600});
  try {
    page.on('console', (m) => {
      if (m.type() === 'error') errors.push('console: ' + m.text());
    });
    page.on('pageerror', (e) => errors.push('page: ' + e.message));
    page.on('request', (r) => {
      const url = r.url();
      if (!url.startsWith('file:') && !url.startsWith('data:')) {
        errors.push('network request: ' + url);
      }
    });
    await page.goto('file://' + page_path);
    await page.waitForFunction(
        () => window.vantageViewer && window.vantageViewer.ready, null,
        {timeout: 60000});
    await page.evaluate(() => {
      document.getElementById('vantage-panel').style.display = 'none';
    });
    const first = await page.screenshot({path: shot});
    const report = {ready: true, errors};
    if (reset_shot) {
      await page.evaluate(() => {
        window.vantageViewer.orbitStep(0.8);
        window.vantageViewer.orbitEnd();
      });
      // The turn must change the picture for the reset to show anything.
      report.turned_changed = !first.equals(await page.screenshot());
      await page.evaluate(
          () => document.getElementById('vantage-reset').click());
      await page.screenshot({path: reset_shot});
    }
    console.log(JSON.stringify(report));
  } finally {
    await browser.close();
  }
}

main().catch((e) => {
  console.log(JSON.stringify({ready: false, errors: [String(e)]}));
  process.exit(1);
});
