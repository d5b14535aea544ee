/**
 * Every page has its own title: the browser tab, its history and a bookmark say which lot,
 * DUT or run it is. The title is the page's own heading (its first `h1`), so it cannot drift
 * from what the page says, followed by the app's name.
 */

export const APP_NAME = "gyroqual";

/** "DUT N2612-04 · gyroqual" from the page heading; the app's name alone without one. */
export function pageTitle(heading: string | null | undefined): string {
  const h = (heading ?? "").replace(/\s+/g, " ").trim();
  return h ? `${h} · ${APP_NAME}` : APP_NAME;
}

/**
 * Keeps `document.title` on the first `h1` inside `root` as pages render and load their data
 * ("DUT 17" becomes "DUT N2612-04"); returns the function that stops watching.
 */
export function followHeading(root: HTMLElement, doc: Document = document): () => void {
  const update = () => {
    const next = pageTitle(root.querySelector("h1")?.textContent);
    if (doc.title !== next) doc.title = next;
  };
  update();
  const observer = new MutationObserver(update);
  observer.observe(root, { subtree: true, childList: true, characterData: true });
  return () => observer.disconnect();
}
