// Stored reports: "Generate report" on the lot page queues the report on the worker
// (the embedded thread here), the page polls until it is ready and links the stored PDF, JSON
// and evidence bundle; the same link returns the same bytes again.

import { createHash } from "node:crypto";

export default function (h) {
  const { test, openPage, shot, assert, context, stimLot } = h;

  test("lot page generates a stored report and offers its downloads", async () => {
    const { page, errors } = await openPage(`/lots/${stimLot.id}`);
    const button = page.getByRole("button", { name: "Generate report" });
    await button.waitFor();
    await button.click();
    const status = page.getByRole("status", { name: "Stored report" });
    await status.waitFor();
    await status.getByText("ready").waitFor({ timeout: 180_000 });
    await shot(page, "65-stored-report-ready", { fullPage: false });
    const bundle = status.getByRole("link", { name: "bundle" });
    const href = await bundle.getAttribute("href");
    assert(/^\/api\/v1\/reports\/\d+\/bundle\.zip$/.test(href), `bundle link ${href}`);
    const sums = [];
    for (let i = 0; i < 2; i++) {
      const res = await context.request.get(href, { timeout: 60_000 });
      assert(res.status() === 200, `GET ${href}: HTTP ${res.status()}`);
      assert(res.headers()["content-type"] === "application/zip", `content-type ${res.headers()["content-type"]}`);
      sums.push(createHash("sha256").update(await res.body()).digest("hex"));
    }
    assert(sums[0] === sums[1], `the stored bundle changed between downloads: ${sums.join(" ")}`);
    const id = href.split("/")[4];
    const st = await (await context.request.get(`/api/v1/reports/${id}`)).json();
    assert(st.bundle_sha256 === sums[0], `stored SHA-256 ${st.bundle_sha256} vs ${sums[0]}`);
    const pdf = await context.request.get(await status.getByRole("link", { name: "PDF" }).getAttribute("href"));
    assert((await pdf.body()).subarray(0, 5).toString("latin1") === "%PDF-", "stored PDF");
    assert(!errors.length, `page errors: ${errors.join("; ")}`);
    await page.close();
  });
}
