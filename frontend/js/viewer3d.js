// The 3-D view: viser's own client (served from the installed viser package at /vendor/viser/)
// playing back a .viser scene recording of the result. No live Python session is needed, so
// the same view works on a shared page.

import { urls } from "./api.js";
import { el } from "./schema_form.js";

/** Replaces ``container``'s content with a viewer playing ``sceneUrl``; returns the iframe. */
export function showScene(container, sceneUrl, { caption = "" } = {}) {
  const frame = el("iframe", {
    class: "viser-frame", src: urls.viewer(sceneUrl), title: "3-D scene (viser): drag to orbit, scroll to zoom, space to pause",
    loading: "eager", allow: "fullscreen", "data-scene-url": sceneUrl,
  });
  const note = el("p", { class: "viewer-note" },
    caption || "Drag to orbit, right-drag to pan, scroll to zoom; the bar at the bottom plays the spacecraft along its path (space pauses). ",
    el("a", { href: sceneUrl, download: "scene.viser", text: "Download the .viser recording" }), ".");
  container.replaceChildren(frame, note);
  return frame;
}

export function clearScene(container, message) {
  container.replaceChildren(el("p", { class: "empty", text: message }));
}
