// Defines no test: vitest fails the file.
export const nothing = 0;
