// The native tools the benches run (lambdatwist-native, lambdatwist-peers) and the headerless
// float64 files they read and write.
import { spawnSync } from 'node:child_process';
import { existsSync, readFileSync, writeFileSync } from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

/** The package's root: the repository, or the installed package. */
export const packageRoot = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..', '..', '..');

// A tool of the native build: the environment variable's path if set, else the build's.
function builtTool(fromEnv: string | undefined, name: string): string | null {
  const candidates = [fromEnv, path.join(packageRoot, 'build', 'native', 'cpp', name)].filter((p): p is string => !!p);
  return candidates.find((p) => existsSync(p)) ?? null;
}

export function nativeTool(): string | null {
  return builtTool(process.env.LAMBDATWIST_NATIVE, 'lambdatwist-native');
}

/** Why the lambdatwist-native rows are empty when the tool is not there. */
export const NATIVE_ABSENT = 'not built (npm run build:native)';

// lambdatwist-peers: PoseLib's P3P compiled beside the core (cpp/CMakeLists.txt), where a PoseLib
// tree was found at build time. Where it was not, the row says how to add it.
export const POSELIB_ABSENT =
  'not built: no PoseLib source tree (github.com/PoseLib/PoseLib, BSD-3) at configure time; to add this row: ' +
  'cmake -S . -B build/native -DPOSELIB_DIR=<PoseLib checkout> && npm run build:native';
export function peersTool(): string | null {
  return builtTool(process.env.LAMBDATWIST_PEERS, 'lambdatwist-peers');
}

/** Runs a tool to its end: its stdout, or why it failed (its stderr, or the error of the spawn). */
export function runTool(tool: string, args: string[]): { stdout: string } | { error: string } {
  const r = spawnSync(tool, args, { encoding: 'utf8', maxBuffer: 1 << 26 });
  if (r.status !== 0) return { error: (r.stderr || String(r.error ?? `exit ${r.status}`)).trim() };
  return { stdout: r.stdout };
}

export function readF64(file: string): Float64Array {
  const b = readFileSync(file);
  const out = new Float64Array(b.length / 8);
  new Uint8Array(out.buffer).set(b);
  return out;
}

/** Writes the values as a headerless float64 file, as readF64 reads it and the native tools do. */
export function writeF64(file: string, values: Float64Array): void {
  writeFileSync(file, new Uint8Array(values.buffer, values.byteOffset, values.byteLength));
}
