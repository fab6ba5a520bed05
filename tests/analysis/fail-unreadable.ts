import { expect, it } from 'vitest';

/**
 * A fixture whose audio cannot be read (no ../shared, no sox) is a failing test that says why, not a
 * skipped one: CI has both, and a silent skip would hide a lost fixture.
 */
export function failUnreadable(name: string, reason: string): void {
  it(`${name}: its audio can be read`, () => {
    expect.fail(reason);
  });
}
