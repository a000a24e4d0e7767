import { expect, it } from 'vitest';

throw new Error('this file throws on import');
// biome-ignore lint/correctness/noUnreachable: the fixture is a file that throws before its test registers
it('never registered', () => expect(1).toBe(1));
