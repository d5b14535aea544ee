// Audit trail page: a limit changed with a reason through the API is found on
// /audit with its fields before and after, its reason and its actor; filters live in the
// URL; the CSV export holds the same entry.

export default function (h) {
  const { test, openPage, shot, api, request, assert, stimLot } = h;

  test("audit trail shows a limit change with its reason, before and after", async () => {
    const limits = await api(`/models/${stimLot.model_id}/limits`);
    const cur = limits.limits.find((l) => l.item_code === "4.4.2");
    assert(cur, "the STIM300 model has a 4.4.2 limit");
    const values = { min: cur.min, typ: cur.typ, max: cur.max, unit: cur.unit, definition: cur.definition };
    const note = `e2e audit: note of version ${cur.version + 1}`;
    const reason = "e2e audit: datasheet revision D restates the scale factor";

    // without a reason the change is refused, naming the field
    const refused = await request("PUT", `/models/${stimLot.model_id}/limits/4.4.2`, { ...values, note });
    assert(refused.status === 422 && refused.body.field === "reason", `no reason: ${JSON.stringify(refused)}`);
    const put = await request("PUT", `/models/${stimLot.model_id}/limits/4.4.2`, { ...values, note, reason });
    assert(put.status === 201, `PUT with a reason: HTTP ${put.status} ${JSON.stringify(put.body)}`);
    const created = put.body;

    const { page, errors } = await openPage("/audit?type=datasheet_limits");
    const table = page.getByRole("table", { name: "Audit entries" });
    const row = table.locator("tbody tr", { hasText: `datasheet_limits ${created.id}` });
    await row.first().waitFor();
    const text = await row.first().innerText();
    assert(text.includes(reason), `the new version's entry has the reason: ${text}`);
    assert(text.includes("create") && text.includes("fields set"), `create entry: ${text}`);
    const me = await api("/auth/me");
    assert(text.includes(me.user.username), `the signed-in actor shown: ${text}`);
    // a create folds its fields: opened, it lists the new version's values
    await row.first().locator("summary").click();
    const fields = await row.first().locator("ul.changes").innerText();
    assert(fields.includes(note) && fields.includes(`version ${cur.version + 1}`), `created fields: ${fields}`);
    // the old version's entry: superseded_at from none to a time, with the same reason
    const old = table.locator("tbody tr", { hasText: `datasheet_limits ${cur.id}` }).filter({ hasText: reason });
    const oldText = await old.first().innerText();
    assert(oldText.includes("superseded_at") && oldText.includes("update"), `old version stamped: ${oldText}`);

    // the record button filters to that record's history, in the URL
    await old.first().getByRole("button", { name: `datasheet_limits ${cur.id}` }).click();
    await page.waitForURL(new RegExp(`type=datasheet_limits&id=${cur.id}`));
    await page.getByRole("status").filter({ hasText: "entr" }).waitFor().catch(() => {});
    const history = await table.locator("tbody tr").allInnerTexts();
    assert(history.length >= 2 && history.every((t) => t.includes(`datasheet_limits ${cur.id}`)), `history: ${history}`);
    assert(history.some((t) => t.includes("create")), "the record's history starts with its creation");
    await page.reload();
    await table.locator("tbody tr").first().waitFor();
    assert((await page.getByLabel("Record id").inputValue()) === String(cur.id), "the filter survives a reload");

    // the CSV export carries the same filters and holds the entry with the reason
    const href = await page.getByRole("link", { name: "Export CSV" }).getAttribute("href");
    assert(href === `/api/v1/audit.csv?record_type=datasheet_limits&record_id=${cur.id}`, `CSV link: ${href}`);
    const csv = await request("GET", href.replace("/api/v1", ""));
    assert(csv.status === 200 && String(csv.body).includes(reason), "the CSV holds the reason");
    assert(String(csv.body).split("\n")[0].startsWith("id,at,actor_kind"), "the CSV has its header");

    await page.goto("/audit?type=datasheet_limits");
    await table.locator("tbody tr", { hasText: `datasheet_limits ${created.id}` }).first().waitFor();
    await shot(page, "50-audit");
    assert(!errors.length, `page errors: ${errors.join("; ")}`);
    await page.close();
  });
}
