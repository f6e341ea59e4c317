// Loads a `symdock view` page in Debian's chromium (headless, through playwright-core) and checks it:
// no console errors or page errors; for a plan page, moving the slider moves the structure (the
// points of the #structure polyline change) and play advances the time; for a campaign page, a click
// on a run fills #detail with that run's fields. Keeps a screenshot.
// Usage: node check.js PAGE.html plan|campaign SCREENSHOT.png
'use strict';
const { chromium } = require('playwright-core');

async function main() {
  const [page_file, kind, shot] = process.argv.slice(2);
  const browser = await chromium.launch({ executablePath: '/usr/bin/chromium', args: ['--no-sandbox', '--disable-gpu'] });
  const errors = [];
  try {
    const page = await browser.newPage({ viewport: { width: 1000, height: 1300 } });
    page.on('console', (m) => { if (m.type() === 'error') errors.push('console: ' + m.text()); });
    page.on('pageerror', (e) => errors.push('pageerror: ' + e.message));
    page.on('requestfailed', (r) => errors.push('request failed: ' + r.url()));
    await page.goto('file://' + page_file, { waitUntil: 'load' });
    const result = { kind };
    if (kind === 'plan') {
      const before = await page.getAttribute('#structure', 'points');
      const max = +(await page.getAttribute('#slider', 'max'));
      await page.$eval('#slider', (s, v) => { s.value = v; s.dispatchEvent(new Event('input')); }, Math.floor(max / 2));
      const middle = await page.getAttribute('#structure', 'points');
      const time_middle = await page.textContent('#time');
      await page.click('#play');
      await page.waitForTimeout(300);
      await page.click('#play');
      const time_played = await page.textContent('#time');
      Object.assign(result, {
        frames: max + 1, structure_moved: before !== middle && middle.length > 0, points: middle.split(' ').length,
        time_middle, play_advanced: time_played !== time_middle });
    } else {
      const rows = await page.$$eval('#runs tr.run', (r) => r.length);
      const before = await page.textContent('#detail');
      await page.click('#runs tr.run:nth-child(3)');
      const after = await page.textContent('#detail');
      Object.assign(result, { rows, detail_changed: before !== after, detail_lines: after.split('\n').length,
                              charts: await page.$$eval('div.chart svg', (s) => s.length) });
    }
    await page.screenshot({ path: shot, fullPage: true });
    result.errors = errors;
    console.log(JSON.stringify(result));
  } finally {
    await browser.close();
  }
}

main().catch((e) => { console.error(e); process.exit(1); });
