// Campaign matrix (live cell states), upload progress and the run's way to its cell, and the
// plan form. The demo (backend/gyroqual/cli/demo.py):
// DUT N2612-11 of the STIM300 lot has no resolution run (5.6.4, item 4.4.25 mandatory for
// category 3), so it is incomplete; every other measurement of it passes.

import { spawnSync } from "node:child_process";
import { readFileSync } from "node:fs";
import { dirname, join, resolve } from "node:path";
import { fileURLToPath } from "node:url";

const REPO = resolve(dirname(fileURLToPath(import.meta.url)), "..", "..", "..");
const BIN = join(REPO, ".venv", "bin");

/**
 * A resolution run (5.6.4) of DUT N2612-11 made by the simulator with the demo's own unit
 * parameters for it and the demo's procedure options (backend/gyroqual/cli/demo_runs.py):
 * the run the demo left out on purpose. Returns the CSV path and the simulated meta.
 */
function simulateResolutionRun(work) {
  const out = join(work, "sim-N2612-11");
  const params = join(work, "N2612-11-params.json");
  const py = spawnSync(
    join(BIN, "python"),
    [
      "-c",
      "import dataclasses, json, sys\n" +
        "from gyroqual.cli.demo_runs import DESIGNS, STIM300_LOT, unit_params\n" +
        "json.dump(dataclasses.asdict(unit_params(DESIGNS[STIM300_LOT], 11, 'N2612-11')), open(sys.argv[1], 'w'))",
      params,
    ],
    { cwd: REPO, encoding: "utf8" },
  );
  if (py.status !== 0) throw new Error(`unit parameters of N2612-11: ${py.stderr}`);
  const sim = spawnSync(
    join(BIN, "gyroqual"),
    [
      "simulate",
      "resolution",
      "--seed",
      "2612011",
      "--out",
      out,
      "--params",
      params,
      "--dut",
      "N2612-11",
      "--option",
      "filter_s=1.0",
      "--option",
      "increments_dps=[0.004, 0.008, 0.012, 0.02]",
      "--option",
      "step_s=20",
    ],
    { cwd: REPO, encoding: "utf8" },
  );
  if (sim.status !== 0) throw new Error(`gyroqual simulate: ${sim.stderr}`);
  return { csv: join(out, "run.csv"), meta: JSON.parse(readFileSync(join(out, "meta.json"), "utf8")) };
}

export default function (h) {
  const { test, openPage, shot, api, assert, work, stimLot, state } = h;

  async function stimCampaign() {
    const campaigns = (await api(`/campaigns?lot_id=${stimLot.id}`)).items;
    const c = campaigns.find((x) => x.code === "DEMO-STIM300-2612");
    assert(c, "the demo campaign of the STIM300 lot");
    return c;
  }

  test("campaign matrix: DUT x measurement with each cell's state in words, reached from the lot page", async () => {
    const campaign = await stimCampaign();
    const { page, errors } = await openPage(`/lots/${stimLot.id}`);
    await page.getByRole("link", { name: "DEMO-STIM300-2612" }).click();
    await page.waitForURL(new RegExp(`/campaigns/${campaign.id}$`));
    await page.getByRole("heading", { name: "Campaign DEMO-STIM300-2612" }).waitFor();
    const table = page.getByRole("table", { name: "Campaign matrix" });
    await table.locator("tbody tr").first().waitFor();
    const m = await api(`/campaigns/${campaign.id}/matrix`);
    const plan = await api(`/plans/${campaign.plan_id}`);
    assert((await table.locator("tbody tr").count()) === m.dut_ids.length, "a row per DUT");
    assert((await table.locator("td.cell").count()) === m.cells.length, "a cell per DUT x measurement");
    // the cells say what the API says, in words (not colour alone)
    for (const s of ["pass", "fail", "pending"]) {
      const n = m.cells.filter((c) => c.state === s).length;
      assert((await page.getByTestId(`count-${s}`).innerText()) === String(n), `${n} ${s} cells counted`);
      if (n) assert((await table.locator(`td[data-state="${s}"]`).first().innerText()).includes(s), `${s} written`);
    }
    // the demo's designed outcomes: N2612-04 and -08 fail, -11 misses its resolution run
    const row = (serial) => table.locator(`tr[data-dut="${serial}"]`);
    assert((await row("N2612-04").getByTestId("row-state").innerText()).includes("fail"), "N2612-04 fails");
    assert((await row("N2612-08").getByTestId("row-state").innerText()).includes("fail"), "N2612-08 fails");
    assert((await row("N2612-01").getByTestId("row-state").innerText()).includes("all pass"), "N2612-01 passes");
    assert((await row("N2612-11").getByTestId("row-state").innerText()).includes("incomplete"), "N2612-11 incomplete");
    const resolution = plan.measurements.find((pm) => pm.kind === "resolution");
    const pending = row("N2612-11").locator(`td[data-state="pending"]`);
    assert((await pending.count()) === 1, "one pending cell of N2612-11");
    const href = await pending.getByRole("link").getAttribute("href");
    assert(
      href === `/runs/upload?dut=N2612-11&kind=resolution&campaign=${campaign.id}&plan_measurement=${resolution.id}`,
      `the pending cell links the upload page prefilled: ${href}`,
    );
    // a cell with a run opens the run
    const failing = row("N2612-04").locator('td[data-state="fail"] a').first();
    assert(/^\/runs\/\d+$/.test(await failing.getAttribute("href")), "a failing cell links its run");
    // the columns are labelled by their condition (the demo plan, backend/gyroqual/cli/demo.py):
    // the sweep at TBASE = 25 degC, the sweep over T1 ... T5 = -40 ... 85 degC, V1 ... V3
    const heads = await table.locator("thead th").allInnerTexts();
    assert(heads.some((h) => /rate sweep at TBASE = 25 degC/.test(h)), `a TBASE column: ${heads.join(" | ")}`);
    assert(heads.some((h) => /rate sweep at T1 … T5 = [-−]40, [-−]10, 25, 55, 85 degC/.test(h)), `a T1 … T5 column: ${heads.join(" | ")}`);
    assert(heads.some((h) => /rate sweep at V1 … V3 = 4\.5, 5, 5\.5 V/.test(h)), `a V1 … V3 column: ${heads.join(" | ")}`);
    assert(heads.some((h) => /tilt, input axis parallel to gravity, at TBASE = 25 degC/.test(h)), `the tilt set-up: ${heads.join(" | ")}`);
    // a failed cell names the failing item(s) as the API lists them: N2612-04 fails 4.4.6 linearity
    const failedCells = m.cells.filter((c) => c.state === "fail");
    assert(failedCells.every((c) => c.failed.length > 0), "every failed cell of the API names its failing items");
    const linearity = row("N2612-04").locator('td[data-state="fail"]', { hasText: "4.4.6" });
    assert((await linearity.count()) === 1, "N2612-04's failed cell names 4.4.6");
    const cellText = await linearity.innerText();
    assert(/4\.4\.6\s+\S/.test(cellText), `the item's name under its code: ${cellText}`);
    const dut08 = (await api("/duts?serial=N2612-08")).items[0];
    const n08 = failedCells.filter((c) => c.dut_id === dut08.id).flatMap((c) => c.failed);
    for (const code of ["4.4.14", "4.4.17", "4.4.21"]) {
      assert(n08.includes(code), `N2612-08 fails ${code}: ${n08}`);
      assert((await row("N2612-08").locator('td[data-state="fail"]', { hasText: code }).count()) === 1, `N2612-08's cell names ${code}`);
    }
    await linearity.scrollIntoViewIfNeeded();
    await shot(page, "40-campaign-failed-cell", { fullPage: false });
    await page.getByText(/● Live: checked/).waitFor();
    await shot(page, "40-campaign");
    assert(!errors.length, `page errors: ${errors.join("; ")}`);
    await page.close();
  });

  test("campaign matrix: upload N2612-11's missing resolution run; its cell turns pass without a reload", async () => {
    const campaign = await stimCampaign();
    const plan = await api(`/plans/${campaign.plan_id}`);
    const resolution = plan.measurements.find((pm) => pm.kind === "resolution");
    const dut = (await api("/duts?serial=N2612-11")).items[0];
    const { csv, meta } = simulateResolutionRun(work);

    // the matrix page stays open; count its polls and their 304s, and mark the document so a
    // reload would show (the mark is gone after one)
    const { page: matrixPage, errors } = await openPage(`/campaigns/${campaign.id}`);
    const polls = { ok: 0, notModified: 0 };
    matrixPage.on("response", (r) => {
      if (!r.url().endsWith(`/campaigns/${campaign.id}/matrix`)) return;
      if (r.status() === 304) polls.notModified += 1;
      else if (r.status() === 200) polls.ok += 1;
    });
    const cell = matrixPage.locator(`#cell-${dut.id}-${resolution.id}`);
    await cell.waitFor();
    assert((await cell.getAttribute("data-state")) === "pending", "pending before the upload");
    const before = await matrixPage.getByTestId("dispositions").innerText();
    await matrixPage.evaluate(() => {
      window.__sameDocument = true;
    });
    const seen = ["pending"];
    const watch = setInterval(async () => {
      const s = await cell.getAttribute("data-state").catch(() => null);
      if (s && s !== seen.at(-1)) seen.push(s);
    }, 150);

    // the upload page, opened from the pending cell's link, prefilled for that cell
    const href = await cell.getByRole("link").getAttribute("href");
    const { page, errors: uploadErrors } = await openPage(href);
    await page.getByText("Known DUT").waitFor();
    assert((await page.getByLabel("Measurement (run kind)").inputValue()) === "resolution", "kind prefilled");
    await page.getByText(/Conditions prefilled from plan .*measurement 13/).waitFor();
    // the conditions are a form of the kind's fields, typed, with the plan's values as defaults
    // (the demo plan's resolution measurement: t_base_degc 25, resolution_filter_s 1)
    const condForm = page.getByRole("table", { name: "Specified conditions" });
    const control = (f) => condForm.locator(`tr[data-field="${f}"]`).locator("input, select");
    assert((await control("t_base_degc").inputValue()) === "25", "TBASE prefilled from the plan");
    assert((await control("resolution_filter_s").inputValue()) === "1", "the filter window prefilled from the plan");
    const rowText = await condForm.locator('tr[data-field="t_base_degc"]').innerText();
    assert(/TBASE, reference temperature \[degC\]/.test(rowText), `label and unit: ${rowText}`);
    // a bad value is refused at its field, and the upload says which field
    await control("settle_time_s").fill("two");
    await condForm.getByText('not a number: "two"').waitFor();
    // the station's conditions of this recording (rates and settling) typed into the form
    const jsonBox = page.getByRole("textbox", { name: /Specified conditions \(JSON/ });
    const extra = {};
    for (const [f, v] of Object.entries(meta.conditions)) {
      if (!(await control(f).count())) {
        extra[f] = v;
        continue;
      }
      const text = Array.isArray(v) ? v.join(", ") : String(v);
      if ((await control(f).evaluate((el) => el.tagName)) === "SELECT") await control(f).selectOption(text);
      else await control(f).fill(text);
    }
    if (!("settle_time_s" in meta.conditions)) await control("settle_time_s").fill("");
    await page.getByText("Conditions as JSON").click();
    if (Object.keys(extra).length) {
      await jsonBox.fill(JSON.stringify({ ...JSON.parse(await jsonBox.inputValue()), ...extra }, null, 2));
    }
    const sent = JSON.parse(await jsonBox.inputValue());
    const wanted = { t_base_degc: 25, resolution_filter_s: 1, ...meta.conditions };
    assert(JSON.stringify(Object.keys(sent).sort()) === JSON.stringify(Object.keys(wanted).sort())
      && Object.entries(wanted).every(([f, v]) => JSON.stringify(sent[f]) === JSON.stringify(v)),
      `the form's conditions ${JSON.stringify(sent)} are the plan's with the recording's: ${JSON.stringify(wanted)}`);
    // equipment is picked from the station's list, with its calibration state
    const stations = await api("/stations");
    const station = stations.items[0];
    await page.locator("select[name=\"station\"]").selectOption(String(station.id));
    const eqList = page.getByRole("list", { name: "Equipment of the station" });
    await eqList.waitFor();
    const eqText = await eqList.innerText();
    const eqs = (await api(`/equipment?station_id=${station.id}`)).items;
    assert(eqs.length > 0 && (await eqList.locator("li").count()) === eqs.length, `every instrument: ${eqText}`);
    // the demo station's thermal chamber is past its calibration date (backend/gyroqual/cli/demo.py)
    const late = eqs.find((e) => e.past_due);
    if (late) assert(eqText.includes("calibration past due since"), `past-due instrument flagged: ${eqText}`);
    assert(/calibrated, due \d{4}-\d\d-\d\d/.test(eqText), `calibration state in words: ${eqText}`);
    const rateTable = eqs.find((e) => e.kind === "rate_table" && !e.past_due) ?? eqs[0];
    await eqList.getByLabel(new RegExp(rateTable.serial_number)).check();
    await eqList.scrollIntoViewIfNeeded();
    await shot(page, "40-campaign-upload-form", { fullPage: true });
    // a slow line, so the progress of the 0.85 MB file can be seen
    const cdp = await page.context().newCDPSession(page);
    await cdp.send("Network.enable");
    await cdp.send("Network.emulateNetworkConditions", {
      offline: false,
      latency: 20,
      downloadThroughput: -1,
      uploadThroughput: 256 * 1024,
    });
    await page.getByLabel("Or choose files").setInputFiles(csv);
    await page.getByRole("button", { name: "Upload" }).click();
    const progress = page.getByRole("progressbar", { name: "Upload progress" });
    let sawProgress = false;
    try {
      await progress.waitFor({ timeout: 5_000 });
      await page.getByText(/\d+ % \(.* of .*\/s, about \d+ s left\)/).waitFor({ timeout: 5_000 });
      sawProgress = true;
      await shot(page, "40-campaign-upload-progress");
    } catch {
      /* a fast machine may finish before the bar is painted: not a failure of the page */
    }
    await cdp.send("Network.emulateNetworkConditions", {
      offline: false,
      latency: 0,
      downloadThroughput: -1,
      uploadThroughput: -1,
    });
    const ok = page.locator(".file-accepted");
    await ok.waitFor({ timeout: 60_000 });
    const text = await ok.innerText();
    assert(/Stored as run #\d+/.test(text), `accepted: ${text}`);
    const runId = Number(/run #(\d+)/.exec(text)[1]);
    state.resolutionRunId = runId;
    const run = await api(`/runs/${runId}`);
    assert(run.plan_measurement_id === resolution.id && run.campaign_id === campaign.id, "the run is the cell's");
    assert(run.station_id === station.id, `the run records the station picked: ${run.station_id}`);
    const toCell = page.getByRole("link", { name: "See its cell in the campaign matrix" });
    assert(
      (await toCell.getAttribute("href")) === `/campaigns/${campaign.id}#cell-${dut.id}-${resolution.id}`,
      "the accepted upload links its matrix cell",
    );

    // back on the untouched matrix page: the cell turns pass by itself
    await matrixPage.waitForFunction(
      (sel) => document.querySelector(sel)?.getAttribute("data-state") === "pass",
      `#cell-${dut.id}-${resolution.id}`,
      { timeout: 120_000, polling: 250 },
    );
    clearInterval(watch);
    assert(await matrixPage.evaluate(() => window.__sameDocument === true), "no reload happened");
    const row = matrixPage.locator(`tr[data-dut="N2612-11"]`);
    assert((await row.getByTestId("row-state").innerText()).includes("all pass"), "N2612-11: every measurement passes");
    // the lot's dispositions follow: one more pass, one fewer incomplete
    const [p0, , i0] = before.match(/\d+/g).map(Number);
    await matrixPage.getByTestId("dispositions").filter({ hasText: `${p0 + 1} pass` }).waitFor();
    const after = (await matrixPage.getByTestId("dispositions").innerText()).match(/\d+/g).map(Number);
    assert(after[2] === i0 - 1, `incomplete ${i0} -> ${after[2]}`);
    const verdicts = await api(`/duts/${dut.id}/verdicts`);
    assert(verdicts.dut.verdict === "pass", `DUT N2612-11 passes: ${verdicts.dut.verdict} ${verdicts.dut.reasons}`);
    // the upload page, once the analysis ends, shows the items it judged and the DUT's verdict
    // (the resolution run judges 4.4.25, IEC 62047-20 Table 4)
    const judged = page.getByRole("status", { name: "Judged items" });
    await judged.waitFor({ timeout: 60_000 });
    const judgedText = await judged.innerText();
    assert(/Judged: .*4\.4\.25 pass/.test(judgedText) && /DUT verdict: ✓ pass/.test(judgedText), `judged: ${judgedText}`);
    await judged.scrollIntoViewIfNeeded();
    await shot(page, "40-campaign-upload-judged", { fullPage: false });
    // the next poll finds nothing new: 304, no matrix built or sent
    for (let i = 0; i < 80 && polls.notModified === 0; i++) await matrixPage.waitForTimeout(250);
    console.log(
      `     cell states seen: ${seen.join(" -> ")}; polls ${polls.ok} x 200, ${polls.notModified} x 304; progress bar seen: ${sawProgress}`,
    );
    assert(polls.notModified > 0, `unchanged polls answered 304 (${polls.notModified} of ${polls.ok + polls.notModified})`);
    await shot(matrixPage, "40-campaign-live");
    // the upload page follows the run's analysis to its end too
    await page.getByText(/Analysis: analyzed/).waitFor({ timeout: 30_000 });
    await toCell.click();
    await page.waitForURL(new RegExp(`/campaigns/${campaign.id}#cell-`));
    await page.locator(`#cell-${dut.id}-${resolution.id}.cell-target`).waitFor();
    assert(!errors.length && !uploadErrors.length, `page errors: ${[...errors, ...uploadErrors].join("; ")}`);
    await page.close();
    await matrixPage.close();
  });

  test("campaign matrix: no polling while the tab is hidden, at once when shown again", async () => {
    const campaign = await stimCampaign();
    const { page, errors } = await openPage(`/campaigns/${campaign.id}`);
    await page.getByText(/● Live: checked/).waitFor();
    let requests = 0;
    page.on("request", (r) => {
      if (r.url().includes(`/campaigns/${campaign.id}/matrix`)) requests += 1;
    });
    const setHidden = (hidden) =>
      page.evaluate((h) => {
        Object.defineProperty(document, "visibilityState", { configurable: true, get: () => (h ? "hidden" : "visible") });
        document.dispatchEvent(new Event("visibilitychange"));
      }, hidden);
    await setHidden(true);
    await page.getByText("Paused while this tab is hidden").waitFor();
    requests = 0;
    await page.waitForTimeout(7_000); // longer than the idle poll period
    assert(requests === 0, `${requests} requests while hidden`);
    await setHidden(false);
    await page.getByText(/● Live: checked/).waitFor();
    assert(requests === 1, `one request when shown again, got ${requests}`);
    assert(!errors.length, `page errors: ${errors.join("; ")}`);
    await page.close();
  });

  test("campaign pages fit a 1024 px laptop window; the campaign list links the matrix", async () => {
    const campaign = await stimCampaign();
    const { page, errors } = await openPage("/campaigns");
    await page.setViewportSize({ width: 1024, height: 700 });
    await page.getByRole("table", { name: "Campaigns" }).getByRole("link", { name: campaign.code }).click();
    await page.getByRole("table", { name: "Campaign matrix" }).locator("tbody tr").first().waitFor();
    const width = await page.evaluate(() => document.documentElement.scrollWidth);
    assert(width <= 1024, `the campaign page is ${width} px wide at a 1024 px window`);
    await shot(page, "40-campaign-1024");
    assert(!errors.length, `page errors: ${errors.join("; ")}`);
    await page.close();
  });

  test("plan form: a bad condition value shows the API's error next to its field; a good one saves version 2", async () => {
    const campaign = await stimCampaign();
    const plan = await api(`/plans/${campaign.plan_id}`);
    const target = plan.measurements.find((pm) => typeof pm.conditions.hold_time_s === "number");
    assert(target, "a measurement of the plan with a hold time");
    const { page, errors } = await openPage(`/plans/${plan.id}`);
    await page.getByRole("button", { name: "Edit plan" }).click();
    await page.waitForURL(/edit=1/);
    await page.reload(); // the form is a deep link too
    const form = page.getByRole("form", { name: "Plan form" });
    const fieldset = form.getByRole("group", { name: `Measurement ${target.ordinal}`, exact: true });
    const hold = fieldset.getByLabel("Hold time [s]");
    assert((await hold.inputValue()) === String(target.conditions.hold_time_s), "the stored hold time");
    const save = form.getByRole("button", { name: /^Save as version \d+$/ });
    assert((await save.innerText()) === `Save as version ${plan.version + 1}`, await save.innerText());

    // not a number: named before anything is sent
    let posts = 0;
    page.on("request", (r) => {
      if (r.method() === "POST" && r.url().endsWith("/api/v1/plans")) posts += 1;
    });
    await hold.fill("sixty");
    await save.click();
    const row = fieldset.locator('tr[data-field="hold_time_s"]');
    await row.locator(".field-error").filter({ hasText: 'not a number: "sixty"' }).waitFor();
    assert(posts === 0, "nothing sent for an input that is not a value");

    // a number the standard's conditions refuse: the API's words, next to the field it names
    await hold.fill("-5");
    await save.click();
    const apiError = row.locator(".field-error");
    await apiError.filter({ hasText: "must be > 0" }).waitFor();
    const text = await apiError.innerText();
    assert(/hold_time_s must be > 0, got -5/.test(text), `the API's error at the field: ${text}`);
    assert((await hold.getAttribute("aria-invalid")) === "true", "the input is marked invalid");
    const described = await hold.getAttribute("aria-describedby");
    assert(described && (await page.locator(`[id="${described}"]`).innerText()) === text, "the input names its error");
    assert(posts === 1, `one POST, got ${posts}`);
    await page.getByRole("alert").filter({ hasText: `measurements[${target.ordinal - 1}].conditions.hold_time_s` }).first().waitFor();
    await fieldset.scrollIntoViewIfNeeded();
    await shot(page, "41-plan-form", { fullPage: false });

    // a good value saves the next version of the plan, with the measurement changed
    await hold.fill("90");
    await save.click();
    await page.waitForURL(/\/plans\/\d+\?saved=1$/);
    await page.getByText(`Saved as version ${plan.version + 1} of`).waitFor();
    const newId = Number(/\/plans\/(\d+)/.exec(page.url())[1]);
    const saved = await api(`/plans/${newId}`);
    assert(saved.name === plan.name && saved.version === plan.version + 1, "a new version of the same plan");
    assert(saved.measurements.length === plan.measurements.length, "every measurement kept");
    const changed = saved.measurements.find((pm) => pm.ordinal === target.ordinal);
    assert(changed.conditions.hold_time_s === 90, `hold time saved: ${JSON.stringify(changed.conditions)}`);
    assert((await api(`/campaigns/${campaign.id}`)).plan_id === plan.id, "the campaign keeps its version");
    assert(!errors.some((e) => !/status of 422/.test(e)), `page errors: ${errors.join("; ")}`);
    await page.close();
  });

  test("plan form: a new plan with a measurement and its conditions", async () => {
    const { page, errors } = await openPage("/plans");
    await page.getByRole("link", { name: "New plan" }).click();
    await page.waitForURL(/\/plans\/new$/);
    const form = page.getByRole("form", { name: "Plan form" });
    await form.getByLabel("Model").selectOption(String(stimLot.model_id));
    await form.getByRole("button", { name: /^Save plan$/ }).click();
    await form.locator(".field-error").filter({ hasText: "a plan needs a name" }).waitFor();
    await form.getByLabel("Plan name").fill("e2e bias check");
    const m1 = form.getByRole("group", { name: "Measurement 1", exact: true });
    await m1.getByLabel("Run kind").selectOption("static");
    await m1.getByLabel("Label").fill("bias and noise at TBASE");
    for (const [field, value] of [
      ["data_length_s", "3600"],
      ["t_base_degc", "25"],
      ["arw_tau_range_s", "0.1, 10"],
    ]) {
      await m1.getByLabel("Add a condition").selectOption(field);
      await m1.getByRole("button", { name: "Add", exact: true }).click();
      await m1.locator(`tr[data-field="${field}"] input`).fill(value);
    }
    await form.getByRole("button", { name: /^Save plan$/ }).click();
    await page.waitForURL(/\/plans\/\d+\?saved=1$/);
    const id = Number(/\/plans\/(\d+)/.exec(page.url())[1]);
    const p = await api(`/plans/${id}`);
    assert(p.name === "e2e bias check" && p.version === 1 && p.model_id === stimLot.model_id, "the new plan");
    assert(
      JSON.stringify(p.measurements[0].conditions) ===
        JSON.stringify({ t_base_degc: 25, data_length_s: 3600, arw_tau_range_s: [0.1, 10] }),
      `its conditions: ${JSON.stringify(p.measurements[0].conditions)}`,
    );
    // the plan page names the mandatory items a static run alone cannot give
    await page.getByText("No measurement of this plan produces these items").waitFor();
    assert(!errors.length, `page errors: ${errors.join("; ")}`);
    await page.close();
  });
}
