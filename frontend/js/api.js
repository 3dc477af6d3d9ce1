// HTTP client for the OrbitDeck service (contract: docs in backend/orbitdeck/api).
// Every call returns parsed JSON or throws ApiError carrying the status and the body's detail.

export class ApiError extends Error {
  constructor(status, detail, url) {
    const text = typeof detail === "string" ? detail : Array.isArray(detail)
      ? detail.map((e) => `${e.loc}: ${e.msg}`).join("; ") : JSON.stringify(detail);
    super(`${status}: ${text}`);
    this.status = status;
    this.detail = detail;
    this.url = url;
  }
  /** The 422 field errors [{loc, value, msg}], or [] for other errors. */
  get fieldErrors() {
    return this.status === 422 && Array.isArray(this.detail) ? this.detail : [];
  }
}

async function request(method, url, body, headers = {}) {
  const init = { method, headers: { Accept: "application/json", ...headers } };
  if (body !== undefined) {
    init.headers["Content-Type"] = "application/json";
    init.body = JSON.stringify(body);
  }
  let response;
  try {
    response = await fetch(url, init);
  } catch (err) {
    throw new ApiError(0, `service unreachable (${err.message})`, url);
  }
  const text = await response.text();
  let data = null;
  try { data = text ? JSON.parse(text) : null; } catch { data = text; }
  if (!response.ok) {
    const detail = data && typeof data === "object" && "detail" in data ? data.detail : (data || response.statusText);
    throw new ApiError(response.status, detail, url);
  }
  return data;
}

export const api = {
  health: () => request("GET", "/api/health"),
  presets: () => request("GET", "/api/presets"),
  schema: () => request("GET", "/api/schema"),
  thrusters: () => request("GET", "/api/thrusters"),
  /** ``key``: an Idempotency-Key; sending the same spec again with it returns the first job. */
  submit: (spec, key) => request("POST", "/api/jobs", spec, key ? { "Idempotency-Key": key } : {}),
  partial: (id, since) => request("GET", `/api/jobs/${encodeURIComponent(id)}/partial?since=${since}`),
  validate: (spec) => request("POST", "/api/jobs/validate", spec),
  job: (id) => request("GET", `/api/jobs/${encodeURIComponent(id)}`),
  jobs: (ids) => ids.length ? request("GET", `/api/jobs?ids=${ids.map(encodeURIComponent).join(",")}`) : Promise.resolve([]),
  result: (id, maxPoints) => request("GET", `/api/jobs/${encodeURIComponent(id)}/result${maxPoints ? `?max_points=${maxPoints}` : ""}`),
  cancel: (id) => request("POST", `/api/jobs/${encodeURIComponent(id)}/cancel`),
  share: (id) => request("POST", `/api/jobs/${encodeURIComponent(id)}/share`),
  shared: (token) => request("GET", `/api/share/${encodeURIComponent(token)}`),
  sharedResult: (token, maxPoints) => request("GET", `/api/share/${encodeURIComponent(token)}/result${maxPoints ? `?max_points=${maxPoints}` : ""}`),
  submitSweep: (body) => request("POST", "/api/sweeps", body),
  sweep: (id) => request("GET", `/api/sweeps/${encodeURIComponent(id)}`),
};

/** URLs the page links to rather than fetches as JSON. */
export const urls = {
  events: (id) => `/api/jobs/${encodeURIComponent(id)}/events`,
  jobScene: (id) => `/api/jobs/${encodeURIComponent(id)}/scene.viser`,
  sharedScene: (token) => `/api/share/${encodeURIComponent(token)}/scene.viser`,
  jobExport: (id, fmt) => `/api/jobs/${encodeURIComponent(id)}/export/${fmt}`,
  sharedExport: (token, fmt) => `/api/share/${encodeURIComponent(token)}/export/${fmt}`,
  viewer: (sceneUrl) => `/vendor/viser/index.html?playbackPath=${encodeURIComponent(sceneUrl)}&darkMode`,
};
