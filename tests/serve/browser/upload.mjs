// Headless Chromium drives the service's page: upload a rendered fixture, plan, read the overlay.
// Usage: node upload.mjs URL DEPTH INTRINSICS MASK SCREENSHOT  (prints one JSON line)
import { chromium } from "playwright-core";

const [url, depth, intrinsics, mask, screenshot] = process.argv.slice(2);
const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM || "/usr/bin/chromium",
  args: ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync"],
});
try {
  const page = await browser.newPage({ viewport: { width: 1200, height: 900 } });
  const errors = [];
  page.on("pageerror", (error) => errors.push(String(error)));
  await page.goto(url);
  await page.waitForSelector("#policy option", { state: "attached" });
  await page.setInputFiles("#depth", depth);
  await page.setInputFiles("#intrinsics", intrinsics);
  await page.setInputFiles("#segmask", mask);
  await page.selectOption("#policy", "cem");
  await page.click("#plan-button");
  await page.waitForFunction(() => Number(document.getElementById("canvas").dataset.grasps) > 0
    || document.getElementById("status").className === "error", null, { timeout: 30000 });
  const result = await page.evaluate(() => {
    const canvas = document.getElementById("canvas");
    const context = canvas.getContext("2d");
    const pixels = context.getImageData(0, 0, canvas.width, canvas.height).data;
    let red = 0;
    for (let i = 0; i < pixels.length; i += 4) {
      if (pixels[i] > 230 && pixels[i + 1] < 60 && pixels[i + 2] < 60) red += 1;
    }
    return {
      grasps: Number(canvas.dataset.grasps), width: canvas.width, height: canvas.height,
      redPixels: red, status: document.getElementById("status").textContent,
      rows: document.querySelectorAll("#results tbody tr").length,
    };
  });
  await page.screenshot({ path: screenshot, fullPage: true });
  result.errors = errors;
  console.log(JSON.stringify(result));
} finally {
  await browser.close();
}
