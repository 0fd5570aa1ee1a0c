// 3DFlow service worker: network first, cache as the offline fallback.
// Every successful GET of this origin is stored, so the last build seen online keeps
// working offline; a new deploy is always fetched first, so a stale build is never served
// while the network is up. Build files are content-hashed by trunk, so old entries are
// simply never asked for again; they are pruned when a new index.html is cached.
const CACHE = "threedflow-v1";

// On install, cache the page and every file the current index.html refers to (trunk's
// hashed app files), the worker files and the demo, so the first visit already works
// offline afterwards.
self.addEventListener("install", (event) => {
  self.skipWaiting();
  event.waitUntil((async () => {
    const cache = await caches.open(CACHE);
    try {
      const resp = await fetch("./index.html", { cache: "no-store" });
      const html = await resp.text();
      const refs = new Set(["./", "./worker.js", "./worker_bg.wasm", "./worker_loader.js", "./static/demo.zip"]);
      for (const m of html.matchAll(/\.\/[A-Za-z0-9_\-./]+\.(?:js|wasm|png|webmanifest|css)/g)) refs.add(m[0]);
      await cache.put("./index.html", new Response(html, { headers: { "content-type": "text/html" } }));
      await Promise.all([...refs].map((u) => cache.add(u).catch(() => {})));
    } catch (e) {
      // Offline during install: the next online visit fills the cache.
    }
  })());
});

self.addEventListener("activate", (event) => {
  event.waitUntil(self.clients.claim());
});

async function prune(cache, html) {
  // Keep only hashed assets referenced by the current index.html (plus static files).
  const keys = await cache.keys();
  for (const req of keys) {
    const path = new URL(req.url).pathname.split("/").pop();
    const hashed = /-[0-9a-f]{16}(_bg)?\.(js|wasm|css)$/.test(path);
    if (hashed && !html.includes(path)) await cache.delete(req);
  }
}

self.addEventListener("fetch", (event) => {
  const req = event.request;
  if (req.method !== "GET" || new URL(req.url).origin !== self.location.origin) return;
  event.respondWith(
    fetch(req)
      .then(async (resp) => {
        if (resp.ok && resp.type === "basic") {
          const cache = await caches.open(CACHE);
          await cache.put(req, resp.clone());
          if (req.mode === "navigate") {
            resp.clone().text().then((html) => prune(cache, html));
          }
        }
        return resp;
      })
      .catch(async () => {
        const cached = await caches.match(req, { ignoreSearch: req.mode === "navigate" });
        if (cached) return cached;
        if (req.mode === "navigate") {
          const index = await caches.match("./index.html") || await caches.match("./");
          if (index) return index;
        }
        return new Response("offline and not cached", { status: 503 });
      })
  );
});
