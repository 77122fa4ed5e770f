// Loads a viewer folder in headless Chromium (Debian's /usr/bin/chromium, software WebGL) from
// `wavelux view --serve`, waits for the page to report it rendered, and saves a screenshot of
// the canvas. Fails (exit 1) when the page logs any console error or uncaught exception, or
// does not become ready within the timeout.
//
// Usage: node browser_test.mjs WAVELUX LIT.glb VIEWER_DIR SCREENSHOT.png [FRAMES_JSON]
//   FRAMES_JSON: also time 21 finished redraws and write {"frame_ms_median": …} there.
import { spawn } from 'node:child_process';
import { writeFile } from 'node:fs/promises';
import { chromium } from 'playwright-core';

const [wavelux, glb, folder, screenshot, framesJson] = process.argv.slice(2);
if (!screenshot) {
  console.error('usage: node browser_test.mjs WAVELUX LIT.glb VIEWER_DIR SCREENSHOT.png [FRAMES_JSON]');
  process.exit(2);
}
const executablePath = process.env.CHROMIUM ?? '/usr/bin/chromium';

const server = spawn(wavelux, ['view', glb, '--out', folder, '--serve', '0', '--quiet'],
                     { stdio: ['ignore', 'pipe', 'inherit'] });
const url = await new Promise((resolve, reject) => {
  let text = '';
  server.stdout.on('data', (d) => {
    text += d;
    const m = text.match(/serving (http:\/\/127\.0\.0\.1:\d+\/)/);
    if (m) resolve(m[1]);
  });
  server.on('exit', (code) => reject(new Error(`wavelux view exited with ${code}`)));
});

const problems = [];
let browser;
try {
  browser = await chromium.launch({
    executablePath,
    args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist'],
  });
  const page = await browser.newPage({ viewport: { width: 1024, height: 1024 }, deviceScaleFactor: 1 });
  page.on('console', (m) => { if (m.type() === 'error') problems.push(`console error: ${m.text()}`); });
  page.on('pageerror', (e) => problems.push(`uncaught exception: ${e.message}`));
  // three.js's loaders read a response as a stream and may cancel it once Content-Length bytes
  // arrived, before the server's close: Chromium then reports net::ERR_ABORTED for a request
  // whose whole response (status 200) the page has. Any other failure is a problem.
  const failures = [];
  page.on('requestfailed', (r) => failures.push(r));
  page.on('response', (r) => { if (r.status() >= 400) problems.push(`HTTP ${r.status()}: ${r.url()}`); });
  await page.goto(url + '?capture');
  await page.waitForFunction(() => window.wavelux && (window.wavelux.ready || window.wavelux.error),
                             null, { timeout: 120000 });
  const state = await page.evaluate(() => window.wavelux);
  for (const r of failures) {
    const response = await r.response();
    const benign = r.failure()?.errorText === 'net::ERR_ABORTED' && response && response.status() === 200;
    if (!benign) problems.push(`request failed: ${r.url()} (${r.failure()?.errorText})`);
    else console.log(`cancelled after its whole response: ${r.url()}`);
  }
  if (state.error) problems.push(`viewer error: ${state.error}`);
  console.log(`state ${JSON.stringify(state)}`);
  await page.locator('#view').screenshot({ path: screenshot });
  console.log(`rendered ${url} → ${screenshot}`);
  if (framesJson) {
    const times = await page.evaluate(() => {
      const out = [];
      for (let i = 0; i < 21; ++i) out.push(window.waveluxTimeFrame());
      return out.sort((a, b) => a - b);
    });
    // The canvas's pixels, and the scene pass's samples: 2 × 2 supersampling of 4× MSAA.
    const pixels = await page.evaluate(() => [document.getElementById('view').width,
                                               document.getElementById('view').height]);
    await writeFile(framesJson, JSON.stringify({ frame_ms_median: times[10], frame_ms: times, pixels,
                                                 samples_per_pixel: 16 }) + '\n');
  }
} catch (e) {
  problems.push(String(e));
} finally {
  if (browser) await browser.close();
  server.kill('SIGTERM');
}
for (const p of problems) console.error(p);
process.exit(problems.length ? 1 : 0);
