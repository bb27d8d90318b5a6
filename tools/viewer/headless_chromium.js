// Headless Chromium for scripted looks at a viewer page (tests and
// tools/bench-viewer), through playwright-core from the viewer's npm
// packages: WebGL works without a GPU, and the page is offline.
'use strict';
const {chromium} = require('playwright-core');

// The browser at `executable` and a new offline page of `viewport` size.
async function openOfflinePage(executable, viewport) {
  const browser = await chromium.launch({
    executablePath: executable,
    // No GPU on these machines: WebGL through SwiftShader (on the CPU),
    // which Chromium now enables only when asked.
    args: [
      '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
      '--ignore-gpu-blocklist'
    ],
  });
  const context = await browser.newContext({viewport, offline: true});
  return {browser, page: await context.newPage()};
}

module.exports = {openOfflinePage};
