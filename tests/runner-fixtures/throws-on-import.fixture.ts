import { expect, it } from 'vitest';

throw new Error('this file throws on import');
it('never registered', () => expect(1).toBe(1));
