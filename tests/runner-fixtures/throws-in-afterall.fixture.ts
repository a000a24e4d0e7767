import { afterAll, expect, it } from 'vitest';

afterAll(() => {
  throw new Error('this file throws in afterAll');
});
it('passes before the hook throws', () => expect(1).toBe(1));
