/** The study page's calls to the study server (src/study/node/server.ts); the shapes are the shared schemas. */
import type {
  ApiErrorBody,
  CreateSessionBody,
  Finished,
  ResponseBody,
  ResponseSaved,
  SessionCreated,
  SessionState,
  StudyInfo,
} from '../../study/api-schemas.ts';

export type { ClientTrial, StudyInfo } from '../../study/api-schemas.ts';

export class ApiError extends Error {
  constructor(
    readonly status: number,
    message: string,
  ) {
    super(message);
  }
}

export async function call<T>(method: string, url: string, body?: unknown, token?: string): Promise<T> {
  const headers: Record<string, string> = {};
  if (body !== undefined) headers['content-type'] = 'application/json';
  if (token) headers.authorization = `Bearer ${token}`;
  let r: Response;
  try {
    r = await fetch(url, { method, headers, body: body === undefined ? undefined : JSON.stringify(body) });
  } catch {
    throw new ApiError(0, 'The study server cannot be reached. Check your connection and try again.');
  }
  const text = await r.text();
  let json: unknown = null;
  try {
    json = text ? JSON.parse(text) : null;
  } catch {
    json = null;
  }
  if (!r.ok) {
    const e = json as Partial<ApiErrorBody> | null;
    const wait = r.headers.get('retry-after');
    const msg =
      r.status === 429
        ? `Too many requests: please wait ${wait ?? 'a few'} seconds and try again.`
        : (e?.message ?? `${r.status} ${r.statusText}`);
    throw new ApiError(r.status, msg);
  }
  return json as T;
}

export const api = {
  study: () => call<StudyInfo>('GET', '/api/study'),
  createSession: (body: CreateSessionBody) => call<SessionCreated>('POST', '/api/sessions', body),
  session: (token: string) => call<SessionState>('GET', '/api/session', undefined, token),
  respond: (token: string, body: ResponseBody) =>
    call<ResponseSaved>('POST', '/api/session/responses', body, token),
  finish: (token: string) => call<Finished>('POST', '/api/session/finish', {}, token),
};
