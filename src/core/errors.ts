/**
 * The one error type of every reader: it names the file, the place in it (line, byte offset,
 * JSON path, tier/interval...) and what was expected, so a user can fix the input.
 */
export class FormatError extends Error {
  readonly file: string;
  readonly where: string;
  readonly expected: string;

  constructor(file: string, where: string, expected: string, found?: string) {
    super(`${file}: ${where}: expected ${expected}${found === undefined ? '' : `, found ${found}`}`);
    this.name = 'FormatError';
    this.file = file;
    this.where = where;
    this.expected = expected;
  }
}
