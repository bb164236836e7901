/** HTTP helpers for the studio server's JSON API (docs/studio.md). The token, when the
 * server has one, travels in the `kinegraph_token` cookie the first page load set, so a
 * same-origin fetch carries it. */

export class ApiError extends Error {
  constructor(readonly status: number, message: string) {
    super(message);
  }
}

/** fetch relative to the server root. */
export function api(path: string, init?: RequestInit): Promise<Response> {
  return fetch(path.startsWith("/") ? path : `/${path}`, { credentials: "same-origin", ...init });
}

/** A JSON request; a 4xx/5xx answer raises ApiError with the server's one-line error. */
export async function apiJson<T>(path: string, method = "GET", body?: unknown): Promise<T> {
  const init: RequestInit = { method };
  if (body !== undefined) {
    init.body = JSON.stringify(body);
    init.headers = { "Content-Type": "application/json" };
  }
  const response = await api(path, init);
  const text = await response.text();
  let data: unknown = null;
  try {
    data = text ? JSON.parse(text) : null;
  } catch {
    data = null;
  }
  if (!response.ok) {
    const message = data && typeof data === "object" && "error" in data ? String((data as { error: unknown }).error) : `${method} ${path}: HTTP ${response.status}`;
    throw new ApiError(response.status, message);
  }
  return data as T;
}
