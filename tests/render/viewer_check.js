// Opens a viewer page in headless Chromium, offline (through
// tools/viewer/headless_chromium.js), waits for its first frame, and writes
// a screenshot of the canvas alone (the control panel hidden). Prints one
// JSON line: {"ready": bool, "errors": [...]}; errors are console errors,
// page exceptions and any network request.
// Usage: NODE_PATH=BUILD/viewer/node_modules node viewer_check.js CHROMIUM
//        PAGE.html SHOT.png
'use strict';
const path = require('path');
const {openOfflinePage} =
    require(path.join(__dirname, '../../tools/viewer/headless_chromium.js'));

async function main() {
  const [executable, page_path, shot] = process.argv.slice(2);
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
    await page.screenshot({path: shot});
    console.log(JSON.stringify({ready: true, errors}));
  } finally {
    await browser.close();
  }
}

main().catch((e) => {
  console.log(JSON.stringify({ready: false, errors: [String(e)]}));
  process.exit(1);
});
