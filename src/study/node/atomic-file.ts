import {
  closeSync,
  fstatSync,
  fsync,
  fsyncSync,
  ftruncateSync,
  openSync,
  readSync,
  renameSync,
  rmSync,
  statSync,
  writeSync,
} from 'node:fs';
import { open, rename, rm } from 'node:fs/promises';
import path from 'node:path';

let counter = 0;

/**
 * Durable atomic replace: write a temp file beside the target, fsync it, rename it over the target,
 * fsync the folder. A crash at any point leaves either the old or the new file, never a torn one.
 * Synchronous on purpose: the study server persists inside one request, with no interleaving.
 */
export function writeFileAtomicSync(target: string, data: Uint8Array | string): void {
  const dir = path.dirname(target);
  const tmp = path.join(dir, `.${path.basename(target)}.${process.pid}.${++counter}.tmp`);
  const bytes = typeof data === 'string' ? Buffer.from(data) : data;
  let fd = -1;
  try {
    fd = openSync(tmp, 'w', 0o600);
    let off = 0;
    while (off < bytes.length) off += writeSync(fd, bytes, off, bytes.length - off);
    fsyncSync(fd);
    closeSync(fd);
    fd = -1;
    renameSync(tmp, target);
  } catch (e) {
    if (fd >= 0) closeSync(fd);
    rmSync(tmp, { force: true });
    throw e;
  }
  try {
    const dfd = openSync(dir, 'r');
    try {
      fsyncSync(dfd);
    } finally {
      closeSync(dfd);
    }
  } catch {
    // Some file systems cannot fsync a folder; the rename is still atomic.
  }
}

/**
 * writeFileAtomicSync without blocking the event loop: the same temp file + fsync + rename + folder
 * fsync. `mayReplace` is asked just before the rename; when it says no (a newer file was written
 * meanwhile), the temp file is removed and false returned.
 */
export async function writeFileAtomic(
  target: string,
  data: Uint8Array,
  mayReplace: () => boolean = () => true,
): Promise<boolean> {
  const dir = path.dirname(target);
  const tmp = path.join(dir, `.${path.basename(target)}.${process.pid}.${++counter}.tmp`);
  try {
    const fh = await open(tmp, 'w', 0o600);
    try {
      let off = 0;
      while (off < data.length) {
        const { bytesWritten } = await fh.write(data, off, data.length - off);
        if (bytesWritten <= 0) throw new Error(`${tmp}: the write made no progress`);
        off += bytesWritten;
      }
      await fh.sync();
    } finally {
      await fh.close();
    }
    if (!mayReplace()) {
      await rm(tmp, { force: true });
      return false;
    }
    await rename(tmp, target);
  } catch (e) {
    await rm(tmp, { force: true }).catch(() => {});
    throw e;
  }
  try {
    const dh = await open(dir, 'r');
    try {
      await dh.sync();
    } finally {
      await dh.close();
    }
  } catch {
    // Some file systems cannot fsync a folder; the rename is still atomic.
  }
  return true;
}

/**
 * Appends one line and (unless `sync: false`: the caller fsyncs later, syncFile) fsyncs it. Short
 * writes are continued; if the line cannot be written whole (disk full...), the file is cut back to its
 * previous length so no partial line stays, and the error is thrown. A file left ending mid-line by an
 * earlier crash gets a line break first, so this line is never glued onto the torn one (`cleanEnd`: a
 * length at which the caller knows the file ends with a line break, its own last append; the last
 * byte is read only when the file has another length). Returns the file's length after the line.
 */
export function appendLineSync(
  file: string,
  line: string,
  options: { sync?: boolean; cleanEnd?: number } = {},
): number {
  const fd = openSync(file, 'a+', 0o600);
  try {
    const start = fstatSync(fd).size;
    let head = '';
    if (start > 0 && start !== options.cleanEnd) {
      const last = Buffer.alloc(1);
      readSync(fd, last, 0, 1, start - 1);
      if (last[0] !== 0x0a) head = '\n';
    }
    const bytes = Buffer.from(`${head}${line}\n`);
    try {
      let off = 0;
      while (off < bytes.length) {
        const n = writeSync(fd, bytes, off, bytes.length - off);
        if (n <= 0) throw new Error(`${file}: the journal write made no progress`);
        off += n;
      }
      if (options.sync !== false) fsyncSync(fd);
    } catch (e) {
      try {
        ftruncateSync(fd, start);
      } catch {
        // Cannot cut it back: the torn line is skipped when the journal is read.
      }
      throw e;
    }
    return start + bytes.length;
  } finally {
    closeSync(fd);
  }
}

/** fsync of a file's data written through any descriptor (Linux flushes the file, not the descriptor). */
export async function syncFile(file: string): Promise<void> {
  const fh = await open(file, 'r');
  try {
    await fh.sync();
  } finally {
    await fh.close();
  }
}

export function syncFileSync(file: string): void {
  const fd = openSync(file, 'r');
  try {
    fsyncSync(fd);
  } finally {
    closeSync(fd);
  }
}

/**
 * fsync of one file through a descriptor kept open: a group commit is one call to the thread pool
 * (not open + fsync + close, three round trips through a busy event loop), and a write-back error is
 * reported to it (Linux reports one to the descriptors open when it happened). Reopened when the
 * path names another file than the one open; closed once no fsync is in flight.
 */
export class FileSyncer {
  private fd = -1;
  private ino = -1;
  private inflight: Promise<void> | null = null;
  private closing = false;

  constructor(readonly file: string) {}

  async sync(): Promise<void> {
    if (this.closing) throw new Error(`${this.file}: closed`);
    const ino = statSync(this.file).ino;
    if (this.fd < 0 || ino !== this.ino) {
      await this.inflight;
      this.release();
      this.fd = openSync(this.file, 'r');
      this.ino = fstatSync(this.fd).ino;
    }
    const fd = this.fd;
    const done = new Promise<void>((resolve, reject) => fsync(fd, (e) => (e ? reject(e) : resolve())));
    this.inflight = done.then(
      () => {},
      () => {},
    );
    await done;
  }

  close(): void {
    this.closing = true;
    if (this.inflight) void this.inflight.then(() => this.release());
    else this.release();
  }

  private release(): void {
    if (this.fd < 0) return;
    try {
      closeSync(this.fd);
    } catch {
      // Already closed: nothing holds it.
    }
    this.fd = -1;
  }
}
