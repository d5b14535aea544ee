/**
 * The DUT's plots: per family (one per measurement of clause 5) the first run's figure drawn,
 * the other runs' (sweeps at other temperatures, say) behind a disclosure that draws them when
 * opened, so the page does not build twenty plots at once. The families of failing items come
 * first, marked, with every figure that backs the failure drawn.
 */

import { type ReactNode, useState } from "react";
import { Link } from "react-router";
import { Figure } from "../../charts/Figure";
import type { DutFigure, FigureFamily } from "./dutFigures";

function LazyDetails({ summary, children }: { summary: string; children: () => ReactNode }) {
  const [open, setOpen] = useState(false);
  return (
    <details className="more-figures" onToggle={(e) => setOpen((e.target as HTMLDetailsElement).open)}>
      <summary>{summary}</summary>
      {open && children()}
    </details>
  );
}

function OneFigure({ f }: { f: DutFigure }) {
  return (
    <div className="dut-figure">
      <Figure figure={f.figure} label={f.label} />
      <p className="sub no-print">
        From <Link to={`/runs/${f.runId}`}>run #{f.runId}</Link>
      </p>
    </div>
  );
}

export function DutFigures({ families }: { families: FigureFamily[] }) {
  return (
    <>
      {families.map((fam) => {
        // a failing item's plots come first and are all drawn, the others behind a disclosure
        const shown = fam.failing.length ? fam.figures.filter((f) => f.failing.length) : fam.figures.slice(0, 1);
        const rest = fam.figures.filter((f) => !shown.includes(f));
        return (
          <section
            key={fam.series}
            className={fam.failing.length ? "figure-family figure-failing" : "figure-family"}
            aria-label={fam.title}
            data-series={fam.series}
          >
            <h3>
              {fam.title}
              {fam.failing.length > 0 && <span className="verdict-fail"> ✗ fails {fam.failing.join(", ")}</span>}
            </h3>
            {shown.map((f) => (
              <OneFigure key={f.key} f={f} />
            ))}
            {rest.length > 0 && (
              <LazyDetails summary={`${rest.length} more: ${rest.map((f) => `run #${f.runId}`).join(", ")}`}>
                {() => rest.map((f) => <OneFigure key={f.key} f={f} />)}
              </LazyDetails>
            )}
          </section>
        );
      })}
    </>
  );
}
