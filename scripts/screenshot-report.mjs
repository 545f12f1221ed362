// Screenshots of a report page in headless Chromium, driven by playwright-core.
// usage: node screenshot-report.mjs REPORT.html OUT_DIR NAME=SELECTOR ...
// `top` takes the first screen of the page; any other name the element the
// CSS selector finds (scrolled into view, its images loaded).
import { chromium } from 'playwright-core';
import { pathToFileURL } from 'node:url';
import path from 'node:path';

const [report, outDir, ...shots] = process.argv.slice(2);
if (!report || !outDir || shots.length === 0) {
  console.error('usage: screenshot-report.mjs REPORT.html OUT_DIR NAME=SELECTOR ...');
  process.exit(2);
}
const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
  args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
    '--disable-background-networking', '--disable-component-update', '--disable-sync'],
});
let failed = false;
try {
  const page = await browser.newPage({ viewport: { width: 1280, height: 900 } });
  await page.goto(pathToFileURL(path.resolve(report)).href, { waitUntil: 'load' });
  for (const shot of shots) {
    const eq = shot.indexOf('=');
    const name = eq < 0 ? shot : shot.slice(0, eq);
    const selector = eq < 0 ? '' : shot.slice(eq + 1);
    const file = path.join(outDir, `${name}.png`);
    if (!selector || selector === 'top') {
      await page.evaluate(() => window.scrollTo(0, 0));
      await page.screenshot({ path: file });
    } else {
      const element = page.locator(selector).first();
      if ((await element.count()) === 0) {
        console.error(`error: ${report}: nothing matches \`${selector}\``);
        failed = true;
        continue;
      }
      await element.scrollIntoViewIfNeeded();
      await element.screenshot({ path: file });
    }
    console.log(file);
  }
} finally {
  await browser.close();
}
process.exit(failed ? 1 : 0);
