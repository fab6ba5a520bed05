/**
 * The study's admin page (/admin.html): asks for the admin token, then shows the progress (participants,
 * answers per condition, trials per sample) from GET /api/admin/summary, refreshed every 10 s, and
 * downloads the answers as CSV or JSON (GET /api/admin/export). The token is kept in this tab's
 * sessionStorage only; every request sends it as a Bearer header.
 */
import type { AdminSummary } from '../../study/api-schemas.ts';
import { ApiError, call } from './api-client.ts';
import './admin.css';

const $ = <T extends HTMLElement>(id: string): T => document.getElementById(id) as T;
const KEY = 'laughmotion-study-admin';
let token = sessionStorage.getItem(KEY) ?? '';
let timer: ReturnType<typeof setInterval> | null = null;

function message(id: string, text: string | null): void {
  const e = $(id);
  e.hidden = !text;
  e.textContent = text ?? '';
}

function cell(tag: 'td' | 'th', text: string | number, numeric = false): HTMLElement {
  const c = document.createElement(tag);
  c.textContent = String(text);
  if (numeric) c.className = 'n';
  return c;
}

function table(id: string, head: string[], rows: (string | number)[][]): void {
  const t = $<HTMLTableElement>(id);
  const tr = document.createElement('tr');
  tr.append(...head.map((h) => cell('th', h)));
  const thead = document.createElement('thead');
  thead.append(tr);
  const tbody = document.createElement('tbody');
  for (const r of rows) {
    const row = document.createElement('tr');
    row.append(...r.map((v, i) => cell('td', v, i > 0 && typeof v === 'number')));
    tbody.append(row);
  }
  t.replaceChildren(thead, tbody);
}

function render(s: AdminSummary): void {
  $('study-name').textContent = `study "${s.study}" (${s.design})`;
  const totals: [string, string | number][] = [
    ['participants', s.participants],
    ['finished', s.finished],
    ['simulated', s.simulated],
    ['trials answered', s.responses],
    ['answers', s.answers],
    [
      'last answer',
      s.lastAnswerAt
        ? new Date(s.lastAnswerAt).toLocaleString([], { dateStyle: 'short', timeStyle: 'short' })
        : '-',
    ],
  ];
  $('totals').replaceChildren(
    ...totals.map(([k, v]) => {
      const d = document.createElement('div');
      const dt = document.createElement('dt');
      dt.textContent = k;
      const dd = document.createElement('dd');
      dd.textContent = String(v);
      d.append(dt, dd);
      return d;
    }),
  );
  table(
    'conditions',
    ['condition', 'answers', 'from finished participants'],
    s.conditions.map((c) => [c.label, c.answers, c.finishedAnswers]),
  );
  table(
    'samples',
    ['sample', 'episode', 'trials answered', ...s.conditions.map((c) => `shown: ${c.label} (finished)`)],
    s.samples.map((x) => [x.id, x.episode, x.trials, ...s.conditions.map((c) => x.shown[c.id] ?? 0)]),
  );
  $('updated').textContent = `Updated ${new Date().toLocaleTimeString()}.`;
  $('progress-view').hidden = false;
}

/** Shows the progress; false when the token was refused. */
async function refresh(): Promise<boolean> {
  try {
    render(await call<AdminSummary>('GET', '/api/admin/summary', undefined, token));
    message('token-error', null);
    return true;
  } catch (e) {
    if (e instanceof ApiError && e.status === 401) {
      sessionStorage.removeItem(KEY);
      $('progress-view').hidden = true;
      stopTimer();
      message('token-error', 'That is not the admin token of this study (see the server start message).');
      return false;
    }
    message('token-error', (e as Error).message);
    return true;
  }
}

function stopTimer(): void {
  if (timer) clearInterval(timer);
  timer = null;
}

function startTimer(): void {
  stopTimer();
  if ($<HTMLInputElement>('auto').checked) timer = setInterval(() => void refresh(), 10_000);
}

async function download(format: 'csv' | 'json'): Promise<void> {
  message('download-error', null);
  const r = await fetch(`/api/admin/export?format=${format}`, {
    headers: { authorization: `Bearer ${token}` },
  });
  if (!r.ok) {
    message('download-error', `Download failed: ${r.status} ${r.statusText}`);
    return;
  }
  const blob = await r.blob();
  const a = document.createElement('a');
  a.href = URL.createObjectURL(blob);
  a.download = `${$('study-name').textContent?.match(/"(.*)"/)?.[1] ?? 'study'}-answers.${format}`;
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 10_000);
}

$('token-form').addEventListener('submit', (e) => {
  e.preventDefault();
  token = $<HTMLInputElement>('token').value.trim();
  if (!token) return message('token-error', 'Enter the admin token.');
  sessionStorage.setItem(KEY, token);
  void refresh().then((ok) => ok && startTimer());
});
$('refresh').addEventListener('click', () => void refresh());
$('auto').addEventListener('change', startTimer);
$('download-csv').addEventListener('click', () => void download('csv'));
$('download-json').addEventListener('click', () => void download('json'));
if (token) void refresh().then((ok) => ok && startTimer());
