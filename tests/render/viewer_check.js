// Opens a viewer page in headless Chromium (playwright-core, installed with
// the viewer's npm packages in the build folder), offline, waits for its
// first frame, and writes a screenshot of the canvas alone (the control
// panel hidden). Prints one JSON line: {"ready": bool, "errors": [...]};
// errors are console errors, page exceptions and any network request.
// Usage: NODE_PATH=BUILD/viewer/node_modules node viewer_check.js CHROMIUM
//        PAGE.html SHOT.png
'use strict';
const { chromium } = require('playwright-core');

async function main() {
  const [executable, page_path, shot] = process.argv.slice(2);
  const errors = [];
  const browser = await chromium.launch({
    executablePath: executable,
    // No GPU here: WebGL through SwiftShader, which Chromium now enables
    // only when asked.
    args: ['--use-angle=swiftshader', '--enable-unsafe-swiftshader',
           '--ignore-gpu-blocklist'],
  });
  try {
    const context = await browser.newContext(
        { viewport: { width: 800, height: 600 }, offline: true });
    const page = await context.newPage();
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
        { timeout: 60000 });
    await page.evaluate(() => {
      document.getElementById('vantage-panel').style.display = 'none';
    });
    await page.screenshot({ path: shot });
    console.log(JSON.stringify({ ready: true, errors }));
  } finally {
    await browser.close();
  }
}

main().catch((e) => {
  console.log(JSON.stringify({ ready: false, errors: [String(e)] }));
  process.exit(1);
});
