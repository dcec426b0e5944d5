// The page's only way to the service: JSON requests to /api/v1 with the CSRF token the
// session needs, errors turned into ApiError carrying the API's problem+json body, and an
// upload with progress (fetch cannot report upload progress, XMLHttpRequest can).

const API = "/api/v1";
const UNSAFE = new Set(["POST", "PUT", "PATCH", "DELETE"]);

/** An answer that is not 2xx, or no answer at all (status 0). */
export class ApiError extends Error {
  constructor(status, problem) {
    super(problem.detail || problem.title || `request failed (${status})`);
    this.name = "ApiError";
    this.status = status;
    this.problem = problem;
  }
}

/** The readable CSRF cookie's value (the session cookie itself is HttpOnly). */
export function csrfToken() {
  const pair = document.cookie.split("; ").find((c) => c.startsWith("exofit_csrf="));
  return pair ? decodeURIComponent(pair.slice("exofit_csrf=".length)) : "";
}

function url(path, query) {
  const base = path.startsWith("/api/") ? path : API + path;
  if (!query) return base;
  const params = query instanceof URLSearchParams ? query : new URLSearchParams();
  if (!(query instanceof URLSearchParams)) {
    for (const [key, value] of Object.entries(query)) {
      if (value === undefined || value === null || value === "") continue;
      for (const one of Array.isArray(value) ? value : [value]) params.append(key, String(one));
    }
  }
  const text = params.toString();
  return text ? `${base}?${text}` : base;
}

function headersFor(method, extra) {
  const headers = new Headers(extra || {});
  if (UNSAFE.has(method)) headers.set("X-CSRF-Token", csrfToken());
  return headers;
}

// A body that is not problem+json (a proxy's page, a cut connection) still becomes a Problem,
// so every caller shows the same kind of message.
async function problemOf(response) {
  const text = await response.text().catch(() => "");
  try {
    const body = JSON.parse(text);
    if (body && typeof body === "object") return body;
  } catch {
    // not JSON: fall through
  }
  return { type: "about:blank", title: response.statusText, status: response.status, detail: text.trim() || `the service answered ${response.status}` };
}

function signedOut(status) {
  if (status === 401) window.dispatchEvent(new CustomEvent("exofit:signed-out"));
}

async function send(method, path, { json, query, headers, body, signal } = {}) {
  const init = { method, headers: headersFor(method, headers), credentials: "same-origin", signal };
  if (json !== undefined) {
    init.headers.set("Content-Type", method === "PATCH" ? "application/merge-patch+json" : "application/json");
    init.body = JSON.stringify(json);
  } else if (body !== undefined) {
    init.body = body;
  }
  let response;
  try {
    response = await fetch(url(path, query), init);
  } catch (error) {
    if (error.name === "AbortError") throw error;
    throw new ApiError(0, { title: "No answer", status: 0, detail: "the service did not answer: check the connection and try again" });
  }
  if (!response.ok) {
    signedOut(response.status);
    throw new ApiError(response.status, await problemOf(response));
  }
  return response;
}

/** A JSON request; resolves to the parsed answer (null for 204). */
export async function api(method, path, options = {}) {
  const response = await send(method, path, options);
  if (response.status === 204) return null;
  const text = await response.text();
  return text ? JSON.parse(text) : null;
}

/** A GET whose answer is text (CSV, .mot). */
export async function getText(path, options = {}) {
  const response = await send("GET", path, options);
  return response.text();
}

/** Every item of a paged list (`items` + `next_cursor`), at most `max` of them. */
export async function listAll(path, { query = {}, max = 1000, signal } = {}) {
  const items = [];
  let cursor = null;
  do {
    const page = await api("GET", path, { query: { ...query, limit: 100, cursor }, signal });
    items.push(...page.items);
    cursor = page.next_cursor;
  } while (cursor && items.length < max);
  return items;
}

/**
 * Uploads a file's bytes as the request body, reporting progress as a fraction 0..1.
 * Resolves to the parsed JSON answer; rejects with ApiError like `api`.
 */
export function upload(path, file, { query, onProgress, headers } = {}) {
  return new Promise((resolve, reject) => {
    const request = new XMLHttpRequest();
    request.open("POST", url(path, query));
    request.withCredentials = true;
    for (const [name, value] of headersFor("POST", headers).entries()) request.setRequestHeader(name, value);
    request.setRequestHeader("Content-Type", "application/octet-stream");
    request.upload.addEventListener("progress", (event) => {
      if (onProgress && event.lengthComputable) onProgress(event.loaded / event.total);
    });
    request.addEventListener("load", () => {
      let body = null;
      try {
        body = request.responseText ? JSON.parse(request.responseText) : null;
      } catch {
        body = null;
      }
      if (request.status >= 200 && request.status < 300) {
        resolve(body);
      } else {
        signedOut(request.status);
        reject(new ApiError(request.status, body && typeof body === "object" ? body : { title: request.statusText, status: request.status, detail: request.responseText || `the service answered ${request.status}` }));
      }
    });
    request.addEventListener("error", () => reject(new ApiError(0, { title: "No answer", status: 0, detail: "the upload did not reach the service: check the connection and try again" })));
    request.send(file);
  });
}
