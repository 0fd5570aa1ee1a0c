import { chromium } from "playwright-core";
import http from "node:http"; import fs from "node:fs"; import path from "node:path";
const dist = "/work/main/dist";
const server = http.createServer((req, res) => { let rel = decodeURIComponent(new URL(req.url,"http://x").pathname); let root = dist; if (rel.startsWith("/shared-data/")) { root = "/work/shared/data"; rel = rel.slice(12); } let p = path.join(root, rel); if (fs.existsSync(p) && fs.statSync(p).isDirectory()) p = path.join(p, "index.html"); if (!fs.existsSync(p)) { res.writeHead(404); return res.end(); } const t = {".js":"text/javascript",".wasm":"application/wasm",".html":"text/html"}[path.extname(p)]||"application/octet-stream"; res.writeHead(200, {"content-type": t}); fs.createReadStream(p).pipe(res); });
await new Promise(r => server.listen(0, "127.0.0.1", r));
const args = ["--no-sandbox","--disable-quic","--no-first-run","--disable-background-networking","--disable-component-update","--disable-sync","--disable-dev-shm-usage","--use-angle=swiftshader","--enable-unsafe-swiftshader"];
const b = await chromium.launch({ executablePath: "/usr/bin/chromium", args, headless: true });
const mode = process.argv[2];
const ctx = await b.newContext(mode === "phone" ? { viewport: { width: 390, height: 844 }, hasTouch: true, isMobile: true } : { viewport: { width: 1200, height: 800 } });
const page = await ctx.newPage();
page.on("pageerror", e => console.log("pageerror", e.message));
const q = mode === "phone" ? "?renderer=webgl" : "?renderer=webgl&url=shared-data/blender_polymodel_mug.zip";
await page.goto(`http://127.0.0.1:${server.address().port}/${q}`);
await page.waitForFunction(() => window.threedflow && window.threedflow.status() && window.threedflow.status().state === "ready", null, { timeout: 60000 });
await page.waitForTimeout(1500);
if (mode === "phone") {
  console.log(JSON.stringify(await page.evaluate(() => window.threedflow.layout())));
  await page.screenshot({ path: "/tmp/phone.png" });
} else {
  await page.evaluate(() => window.threedflow.set({ legend: false }));
  for (const st of [7, 8, 20]) {
    await page.evaluate((st) => window.threedflow.select(22, st), st);
    await page.waitForTimeout(1500);
    await page.evaluate(() => window.threedflow.frame());
    await page.waitForTimeout(1000);
    await page.screenshot({ path: `/tmp/mug-${st}.png` });
    console.log(st, JSON.stringify(await page.evaluate(() => { const s = window.threedflow.status(); return [s.stepAdded, s.stepDeleted, s.edgeSegments, s.faces]; })));
  }
}
await b.close(); server.close();
