// Recorded conditions against the plan (ISO/IEC 17025 7.8.2.1): the seeded STIM300 lot's
// N2612-05 recorded its static run after a 30 s warm-up where its plan measurement states 60 s
// (backend/gyroqual/cli/demo_runs.py RUN_OPTIONS); every other run is recorded as planned.
// The lot review and the DUT page list the deviation with both values and the tolerance.

export default function (h) {
  const { test, openPage, shot, api, assert, stimLot } = h;

  test("plan deviations: the lot review and N2612-05's page show its static run's warm-up, planned 60 s, recorded 30 s", async () => {
    const found = (await api("/duts?serial=N2612-05")).items;
    assert(found.length === 1, "one DUT N2612-05");
    const dut = found[0];
    const runs = (await api(`/runs?dut=${dut.id}&limit=100`)).items;
    const flagged = runs.filter((r) => r.flags.some((f) => f.code === "condition_deviation"));
    assert(flagged.length === 1 && flagged[0].kind === "static", `one flagged run, the static one: ${flagged.map((r) => r.kind)}`);
    const flag = flagged[0].flags.find((f) => f.code === "condition_deviation");
    assert(flag.condition === "warmup_time_s" && flag.planned === 60 && flag.recorded === 30, JSON.stringify(flag));

    // the lot review: one row, this run, both values
    const { page, errors } = await openPage(`/lots/${stimLot.id}`);
    const table = page.getByRole("table", { name: "Deviations from the plan" });
    await table.locator("tbody tr").first().waitFor();
    const rows = table.locator("tbody tr");
    assert((await rows.count()) === 1, `one deviating condition in the lot: ${await rows.allInnerTexts()}`);
    const text = await rows.first().innerText();
    assert(text.includes("N2612-05") && text.includes(`#${flagged[0].id}`), `DUT and run named: ${text}`);
    assert(/warm-up time/.test(text) && text.includes("60 s") && text.includes("30 s"), `both values: ${text}`);
    assert(text.includes("at least the planned value"), `the tolerance: ${text}`);
    await table.scrollIntoViewIfNeeded();
    await shot(page, "15-lot-plan-deviations", { fullPage: false });
    assert(!errors.length, `page errors: ${errors.join("; ")}`);
    await page.close();

    // the DUT page: the same row, and the run marked in the Runs table
    const dutPage = await openPage(`/duts/${dut.id}`);
    const p = dutPage.page;
    const dev = p.getByRole("table", { name: "Deviations from the plan" });
    await dev.locator("tbody tr").first().waitFor();
    const row = await dev.locator("tbody tr").first().innerText();
    assert(row.includes("60 s") && row.includes("30 s"), `DUT page row: ${row}`);
    const runRow = p.getByRole("table", { name: "Runs" }).getByRole("row", { name: new RegExp(`#${flagged[0].id}\\b`) });
    assert((await runRow.innerText()).includes("deviates from the plan"), "the run is marked in the Runs table");
    await dev.scrollIntoViewIfNeeded();
    await shot(p, "15-dut-plan-deviations", { fullPage: false });
    assert(!dutPage.errors.length, `page errors: ${dutPage.errors.join("; ")}`);
    await p.close();
  });
}
