/**
 * The DUT's plots: per family (Allan, PSD, Bode, scale factor, bias over temperature, tilt)
 * the first run's figure drawn, the other runs' (sweeps at other temperatures, say) behind a
 * disclosure that draws them when opened, so the page does not build twenty plots at once.
 */

import { type ReactNode, useState } from "react";
import { Link } from "react-router";
import { Figure } from "../../charts/Figure";
import { type DutFigure, FIGURE_FAMILIES, type FigureFamily } from "./dutFigures";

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
  const known = (f: FigureFamily) => FIGURE_FAMILIES.some((k) => k.series === f.series);
  const main = families.filter(known);
  const others = families.filter((f) => !known(f));
  return (
    <>
      {main.map((fam) => (
        <section key={fam.series} className="figure-family" aria-label={fam.title}>
          <h3>{fam.title}</h3>
          {fam.figures[0] && <OneFigure f={fam.figures[0]} />}
          {fam.figures.length > 1 && (
            <LazyDetails
              summary={`${fam.figures.length - 1} more: ${fam.figures
                .slice(1)
                .map((f) => `run #${f.runId}`)
                .join(", ")}`}
            >
              {() => fam.figures.slice(1).map((f) => <OneFigure key={f.key} f={f} />)}
            </LazyDetails>
          )}
        </section>
      ))}
      {others.length > 0 && (
        <section className="figure-family no-print" aria-label="Other measurement series">
          <h3>Other measurement series</h3>
          <LazyDetails summary={others.map((f) => `${f.title} (${f.figures.length})`).join(", ")}>
            {() => others.flatMap((fam) => fam.figures.map((f) => <OneFigure key={f.key} f={f} />))}
          </LazyDetails>
        </section>
      )}
    </>
  );
}
