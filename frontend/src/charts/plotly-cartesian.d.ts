// plotly.js's cartesian dist ships no types: it has the API of the full dist, whose types
// (a dev dependency, never bundled) describe it.
declare module "plotly.js-cartesian-dist-min" {
  export * from "plotly.js-dist-min";
  export { default } from "plotly.js-dist-min";
}
