/** The study page's calls to the study server (src/study/node/server.ts). */
export interface StudyInfo {
  name: string;
  design: 'pairwise' | 'likert';
  trials: number;
  questions: { id: string; short: string; text: string }[];
  likert: { points: number; labels: string[] } | null;
  simulatedCorpus: boolean;
}

export interface ClientTrial {
  index: number;
  sampleId: string;
  durationS: number;
  audio: string;
  face: string;
  stimuli: { id: string; motion: string }[];
}

export interface SessionState {
  participant: number;
  design: 'pairwise' | 'likert';
  trials: ClientTrial[];
  answered: number[];
  finished: boolean;
  completionCode: string | null;
}

export class ApiError extends Error {
  constructor(
    readonly status: number,
    message: string,
  ) {
    super(message);
  }
}

async function call<T>(method: string, url: string, body?: unknown, token?: string): Promise<T> {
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
    const e = json as { message?: string } | null;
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
  createSession: (body: { consent: true; age?: number | null; gender?: string | null }) =>
    call<{ token: string; participant: number; trials: ClientTrial[] }>('POST', '/api/sessions', body),
  session: (token: string) => call<SessionState>('GET', '/api/session', undefined, token),
  respond: (
    token: string,
    body: {
      trial: number;
      stimuli: string[];
      answers: Record<string, string | number>;
      plays: number;
      elapsedMs: number;
    },
  ) => call<{ saved: boolean }>('POST', '/api/session/responses', body, token),
  finish: (token: string) => call<{ completionCode: string }>('POST', '/api/session/finish', {}, token),
};
