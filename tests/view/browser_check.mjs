// Debian's chromium, headless, driven by puppeteer-core: loads pomnet view's
// page during a live run, waits until it has drawn ROOM's frame sets, then
// reads in one go what the page shows (its DOM: li.person per detection,
// li.track, camera rows, node rows) and its own state (window.pomnetView),
// and keeps a screenshot. Writes them as JSON to OUT.
// usage: node browser_check.mjs URL ROOM SCREENSHOT.png OUT.json
import { writeFileSync } from "node:fs";
import puppeteer from "puppeteer-core";

const [url, room, shot, out] = process.argv.slice(2);
const browser = await puppeteer.launch({
  executablePath: process.env.CHROMIUM || "/usr/bin/chromium",
  headless: true,
  args: ["--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--no-first-run"],
});
const logs = [];
try {
  const page = await browser.newPage();
  page.on("console", (m) => logs.push(m.type() + ": " + m.text()));
  page.on("pageerror", (e) => logs.push("pageerror: " + e.message));
  await page.setViewport({ width: 1300, height: 1000 });
  await page.goto(url, { waitUntil: "load", timeout: 20000 });
  await page.waitForFunction((r) => {
    const v = window.pomnetView;
    const s = v && v.rooms[r];
    return s && s.sets >= 10 && s.detections.length > 0 && s.grid && s.tracks.length > 0 && s.cameras.length > 0 &&
      Object.keys(s.images).length > 0 && Object.keys(v.nodes).length > 0;
  }, { timeout: 30000, polling: 100 }, room);
  await new Promise((r) => setTimeout(r, 500)); // a few more sets drawn
  const result = await page.evaluate((r) => {
    const v = window.pomnetView;
    const s = v.rooms[r];
    const section = document.getElementById("room-" + r);
    return {
      connected: v.connected,
      serverName: v.serverName,
      errors: v.errors,
      setTimeNs: String(s.detectionsTimeNs),
      sets: s.sets,
      state: s.detections,
      dom: [...section.querySelectorAll("li.person")].map((li) => ({
        room: li.dataset.room, x: Number(li.dataset.x), y: Number(li.dataset.y), tag: li.dataset.tag })),
      tracks: [...section.querySelectorAll("li.track")].map((li) => ({
        id: li.dataset.id, x: Number(li.dataset.x), y: Number(li.dataset.y), tag: li.dataset.tag })),
      trails: Object.fromEntries(Object.entries(s.trails).map(([k, p]) => [k, p.length])),
      cameras: [...section.querySelectorAll(".cameras tr[data-camera]")].map((tr) => ({
        camera: tr.dataset.camera, state: tr.dataset.state })),
      images: s.images,
      grid: { cols: s.grid.cols, rows: s.grid.rows, max: s.grid.max },
      nodes: [...document.querySelectorAll("#nodes tr[data-node]")].map((tr) => tr.dataset.node),
    };
  }, room);
  await page.screenshot({ path: shot, fullPage: true });
  result.logs = logs;
  writeFileSync(out, JSON.stringify(result));
  console.log(`browser: ${result.dom.length} people in the DOM, ${result.sets} sets, screenshot ${shot}`);
} catch (e) {
  console.error("browser check failed:", e.message, "\n" + logs.join("\n"));
  process.exitCode = 1;
} finally {
  await browser.close();
}
