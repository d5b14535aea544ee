/**
 * Renders its children once their place comes near the viewport (or the page is printed), so
 * a long page draws its charts (and loads plotly.js) only when the reader gets to them.
 */

import { type ReactNode, useEffect, useRef, useState } from "react";

export function WhenVisible({ children, minHeight = 300 }: { children: ReactNode; minHeight?: number }) {
  const ref = useRef<HTMLDivElement>(null);
  const [shown, setShown] = useState(false);
  useEffect(() => {
    if (shown) return;
    const el = ref.current;
    if (!el || typeof IntersectionObserver === "undefined") {
      setShown(true);
      return;
    }
    const observer = new IntersectionObserver((entries) => entries.some((e) => e.isIntersecting) && setShown(true), {
      rootMargin: "200px",
    });
    observer.observe(el);
    const onPrint = () => setShown(true);
    window.addEventListener("beforeprint", onPrint);
    return () => {
      observer.disconnect();
      window.removeEventListener("beforeprint", onPrint);
    };
  }, [shown]);
  return shown ? (
    children
  ) : (
    <div ref={ref} style={{ minHeight }} className="when-visible">
      <p className="loading">The chart is drawn when you scroll to it.</p>
    </div>
  );
}
