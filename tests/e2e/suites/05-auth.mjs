// Access: the login page, a wrong password refused in words, sign-out, an operator
// who may not edit limits, controls a role may not use disabled with a reason, and no
// Content-Security-Policy violation on the pages that draw plotly figures.

export default function (h) {
  const { test, assert, shot, base, stimLot, accounts } = h;

  /** A browser context with no session (the harness's own context is signed in as admin). */
  async function anonymous() {
    const ctx = await h.context.browser().newContext({ viewport: { width: 1280, height: 900 }, baseURL: base });
    ctx.setDefaultTimeout(15_000);
    return ctx;
  }

  test("auth: a deep link asks to sign in, a wrong password is refused in words, then it comes back", async () => {
    const ctx = await anonymous();
    try {
      const page = await ctx.newPage();
      await page.goto(`/lots/${stimLot.id}`);
      await page.waitForURL(new RegExp(`/login\\?next=${encodeURIComponent(`/lots/${stimLot.id}`)}$`));
      await page.getByRole("heading", { name: "Sign in" }).waitFor();
      assert(!(await page.getByRole("navigation", { name: "Main" }).isVisible()), "no navigation before signing in");
      await shot(page, "00-login");
      const op = accounts.operator;
      await page.getByLabel("User name").fill(op.username);
      await page.getByLabel("Password").fill(`${op.password}-wrong`);
      await page.getByRole("button", { name: "Sign in" }).click();
      const alert = page.getByRole("alert");
      await alert.waitFor();
      assert((await alert.innerText()) === "Wrong user name or password.", `error in words: ${await alert.innerText()}`);
      await shot(page, "00b-login-wrong-password");
      await page.getByLabel("Password").fill(op.password);
      await page.getByRole("button", { name: "Sign in" }).click();
      await page.waitForURL(new RegExp(`/lots/${stimLot.id}$`));
      await page.getByRole("heading", { name: `Lot ${stimLot.lot_code}` }).waitFor();
      const menu = await page.locator(".user-menu").innerText();
      assert(menu.includes("(operator)"), `the header names the role: ${menu}`);
      // sign out: back to the login page, and the session is gone for the API too
      await page.getByRole("button", { name: "Sign out" }).click();
      await page.waitForURL(/\/login/);
      const me = await ctx.request.get(`${base}/api/v1/auth/me`);
      assert(me.status() === 401, `after sign-out /auth/me answers ${me.status()}`);
      await page.goto("/models");
      await page.waitForURL(/\/login\?next=%2Fmodels$/);
      await page.close();
    } finally {
      await ctx.close();
    }
  });

  test("auth: an operator cannot edit limits (403 in words); an auditor's upload button says why it is off", async () => {
    const op = await h.signIn("operator");
    try {
      const r = await op.context.request.fetch(`${base}/api/v1/models/${stimLot.model_id}/limits/4.4.1`, {
        method: "PUT",
        headers: { "X-CSRF-Token": op.csrf },
        data: { max: 1, unit: "deg/s", note: "e2e: an operator tries" },
      });
      assert(r.status() === 403, `operator PUT limit: HTTP ${r.status()}`);
      const body = await r.json();
      assert(/operator role may not PUT/.test(body.detail), `reason in words: ${body.detail}`);
      // the operator may upload: the button is on
      const page = await op.context.newPage();
      await page.goto("/runs/upload");
      assert(await page.getByRole("button", { name: "Upload" }).isEnabled(), "operator may upload");
      await page.close();
    } finally {
      await op.context.close();
    }
    const aud = await h.signIn("auditor");
    try {
      const page = await aud.context.newPage();
      await page.goto("/runs/upload");
      const button = page.getByRole("button", { name: "Upload" });
      await button.waitFor();
      assert(await button.isDisabled(), "the auditor's upload button is disabled");
      const title = await button.getAttribute("title");
      assert(title === "Your role (auditor) may not upload runs: only admins and operators may.", `title: ${title}`);
      await shot(page, "12-upload-auditor");
      await page.close();
    } finally {
      await aud.context.close();
    }
  });

  test("auth: no Content-Security-Policy violation on the pages with plotly figures", async () => {
    const runs = (await h.api(`/runs?limit=1&kind=static`)).items;
    const { page, errors } = await h.openPage(`/runs/${runs[0].id}`);
    const violations = [];
    page.on("console", (m) => {
      if (/Content Security Policy|Refused to/i.test(m.text())) violations.push(m.text());
    });
    await page.addInitScript(() => {
      document.addEventListener("securitypolicyviolation", (e) =>
        console.error(`Refused to load (CSP ${e.violatedDirective}): ${e.blockedURI}`),
      );
    });
    await page.reload();
    await page.getByTestId("figure").locator(".main-svg").first().waitFor({ timeout: 60_000 });
    const csp = (await page.request.get(`${base}/lots`)).headers()["content-security-policy"];
    assert(csp?.includes("script-src 'self'"), `the page carries the CSP: ${csp}`);
    await page.goto(`/lots/${stimLot.id}`);
    await page.getByRole("table", { name: "DUTs" }).locator("tbody tr").first().waitFor();
    await page.waitForLoadState("networkidle");
    assert(!violations.length, `CSP violations: ${violations.join("; ")}`);
    assert(!errors.length, `page errors: ${errors.join("; ")}`);
    await page.close();
  });
}
