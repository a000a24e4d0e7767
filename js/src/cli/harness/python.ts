// The Python peers (OpenCV and PoseLib from PyPI): the virtual environment the benches make on
// first use, the processes that answer one JSON object per line, and the jobs that hand a
// round's trials to bench/pnp_peers.py --serve.
import { spawn, spawnSync, type ChildProcessWithoutNullStreams } from 'node:child_process';
import { existsSync, mkdirSync, readFileSync, rmSync, statSync, writeFileSync } from 'node:fs';
import { homedir } from 'node:os';
import path from 'node:path';
import { createInterface } from 'node:readline';
import { noJob, trialJob, type BenchProgress, type Job } from './harness.js';
import { packageRoot, readF64, writeF64 } from './native.js';

export const PEER_REQUIREMENTS = ['opencv-python-headless==5.1.0.95', 'poselib==2.0.5', 'numpy'];

function venvDir(): string {
  if (process.env.LAMBDATWIST_PEERS_VENV) return process.env.LAMBDATWIST_PEERS_VENV;
  if (existsSync(path.join(packageRoot, 'CMakeLists.txt'))) return path.join(packageRoot, 'build', 'peers-venv');
  return path.join(homedir(), '.cache', 'lambdatwist', 'peers-venv');
}

// Creates the virtual environment on first use; returns its python, or why it cannot. Several
// processes may ask at once (npm test runs two test files at a time): the first takes a lock
// (a directory beside the venv: mkdir is atomic) and builds it, the others wait for the lock to
// go, then find the finished venv.
export function peerPython(progress?: BenchProgress): { python: string } | { error: string } {
  const dir = venvDir();
  const python = path.join(dir, 'bin', 'python');
  const marker = path.join(dir, 'lambdatwist-peers.txt');
  const ready = () => existsSync(marker) && readFileSync(marker, 'utf8') === PEER_REQUIREMENTS.join('\n');
  if (ready()) return { python };
  const lock = `${dir}.lock`;
  mkdirSync(path.dirname(dir), { recursive: true });
  const sleeper = new Int32Array(new SharedArrayBuffer(4));
  for (;;) {
    try {
      mkdirSync(lock);
      break;
    } catch {
      // A lock older than 15 min is left by a process that died: take it over.
      const age = existsSync(lock) ? Date.now() - statSync(lock).mtimeMs : 0;
      if (age > 15 * 60_000) rmSync(lock, { recursive: true, force: true });
      else Atomics.wait(sleeper, 0, 0, 250);
    }
  }
  try {
    if (ready()) return { python };
    return createPeerVenv(dir, python, marker, progress);
  } finally {
    rmSync(lock, { recursive: true, force: true });
  }
}

// pip 22.3 and later installs into another interpreter's environment (--python): then the venv
// is made without a pip of its own, whose install (ensurepip) is about half the venv's cost.
function hostPipTakesPython(): boolean {
  const v = spawnSync('python3', ['-m', 'pip', '--version'], { encoding: 'utf8' });
  const m = v.status === 0 ? /^pip (\d+)\.(\d+)/.exec(v.stdout) : null;
  return m !== null && (Number(m[1]) > 22 || (Number(m[1]) === 22 && Number(m[2]) >= 3));
}

function createPeerVenv(
  dir: string,
  python: string,
  marker: string,
  progress?: BenchProgress,
): { python: string } | { error: string } {
  progress?.('creating the Python peers environment', 0, 1);
  const hostPip = hostPipTakesPython();
  const sys = spawnSync('python3', ['-m', 'venv', ...(hostPip ? ['--without-pip'] : []), dir], { encoding: 'utf8' });
  if (sys.status !== 0)
    return {
      error: `python3 -m venv failed (apt-get install python3-venv): ${(sys.stderr || String(sys.error)).trim()}`,
    };
  const install = ['install', '--quiet', '--disable-pip-version-check', ...PEER_REQUIREMENTS];
  const pip = hostPip
    ? spawnSync('python3', ['-m', 'pip', '--python', python, ...install], { encoding: 'utf8' })
    : spawnSync(python, ['-m', 'pip', ...install], { encoding: 'utf8' });
  if (pip.status !== 0)
    return {
      error: `pip install ${PEER_REQUIREMENTS.join(' ')} failed (PyPI unreachable?): ${pip.stderr.trim().split('\n').slice(-1)[0]}`,
    };
  writeFileSync(marker, PEER_REQUIREMENTS.join('\n'));
  progress?.('creating the Python peers environment', 1, 1);
  return { python };
}

/**
 * A child process that answers one JSON object per line on stdout (the --serve modes of
 * bench/peers.py and bench/pnp_peers.py). `next` is the next object, or throws with the last
 * line of its stderr once it has exited.
 */
export class JsonLineProcess {
  private readonly child: ChildProcessWithoutNullStreams;
  private readonly lines: AsyncIterator<string>;
  private stderr = '';
  // How the process ended (after its stderr is read to the end: its last line says why).
  private readonly closed: Promise<string>;

  constructor(
    command: string,
    args: string[],
    private readonly name: string,
  ) {
    this.child = spawn(command, args, { stdio: ['pipe', 'pipe', 'pipe'] });
    this.child.stderr.on('data', (d) => {
      this.stderr += d;
    });
    this.closed = new Promise((resolve) => {
      this.child.on('error', (e) => resolve(e.message));
      this.child.on('close', (code, signal) => resolve(signal ? `killed by ${signal}` : `exit ${code}`));
    });
    this.lines = createInterface({ input: this.child.stdout })[Symbol.asyncIterator]();
  }

  /** A bench script run by the peers' python: bench/<script> with the arguments. */
  static script(python: string, script: string, args: string[]): JsonLineProcess {
    return new JsonLineProcess(python, [path.join(packageRoot, 'bench', script), ...args], script);
  }

  async next<T = Record<string, unknown>>(): Promise<T> {
    const r = await this.lines.next();
    if (r.done) {
      const how = await this.closed;
      throw new Error(`${this.name} failed (${how}): ${this.stderr.trim().split('\n').slice(-1)[0]}`);
    }
    return JSON.parse(r.value) as T;
  }

  send(line: string): void {
    this.child.stdin.write(`${line}\n`);
  }

  /** Sends a last line and closes the process's stdin. */
  end(line: string): void {
    this.child.stdin.end(`${line}\n`);
  }
}

/** What bench/pnp_peers.py --serve answers per peer of a command: its output file, or why it has none. */
export type PeerOutput = { name: string; error?: string; estimates?: string; results?: string };

// bench/pnp_peers.py --serve: one process for a whole bench (the PnP or the marker table); a
// command per round of trials.
export class PythonPeers {
  private readonly process: JsonLineProcess;
  versions: Record<string, string> = {};

  constructor(python: string) {
    this.process = JsonLineProcess.script(python, 'pnp_peers.py', ['--serve']);
  }

  async start(): Promise<void> {
    this.versions = (await this.process.next<{ versions: Record<string, string> }>()).versions;
  }

  async run(cmd: Record<string, unknown>): Promise<PeerOutput[]> {
    this.process.send(JSON.stringify(cmd));
    return (await this.process.next<{ peers: PeerOutput[] }>()).peers;
  }

  stop(): void {
    this.process.end('');
  }

  /** The peers' process, started (the virtual environment created on first use), or why it cannot run. */
  static async open(progress?: BenchProgress): Promise<PythonPeers | string> {
    const env = peerPython(progress);
    if ('error' in env) return env.error;
    const server = new PythonPeers(env.python);
    await server.start();
    return server;
  }
}

/**
 * The Python peers of one group as one job: round r writes the r-th part of the `count` trials
 * to a file and sends one command for all of them (`command`: the scenario's part of it), each
 * peer's output going into its own array at the trials' offset (`outputDoubles` per trial);
 * `row` makes each peer's row from its outputs, `failed` from why it has none (the peers cannot
 * run: `server` says why; or the peer's error).
 */
export function pythonTrialJob<Row, Peer extends string>(o: {
  label: string;
  server: PythonPeers | string;
  peers: readonly Peer[];
  count: number;
  trials: Float64Array;
  trialDoubles: number;
  outputDoubles: number;
  /** Where the round's files go: `${file}.trials`, and the peers' outputs beside them. */
  file: string;
  /** The answer's key of each peer's output file. */
  output: 'estimates' | 'results';
  command: (input: string, outPrefix: string) => Record<string, unknown>;
  row: (peer: Peer, outputs: Float64Array) => Row;
  failed: (peer: Peer, why: string) => Row;
}): Job<Row> {
  const server = o.server;
  if (typeof server === 'string')
    return noJob(o.label, () => o.peers.map((p) => o.failed(p, `the Python peers cannot run: ${server}`)));
  const outputs = new Map(o.peers.map((p) => [p as string, new Float64Array(o.count * o.outputDoubles)]));
  const errors = new Map<string, string>();
  const run = async (from: number, to: number) => {
    if (to <= from) return;
    const input = `${o.file}.trials`;
    writeF64(input, o.trials.subarray(from * o.trialDoubles, to * o.trialDoubles));
    for (const r of await server.run({ ...o.command(input, o.file), solvers: o.peers })) {
      const file = r[o.output];
      if (r.error || !file) errors.set(r.name, r.error ?? 'no output');
      else outputs.get(r.name)?.set(readF64(file), from * o.outputDoubles);
    }
  };
  return trialJob(o.label, o.count, run, () =>
    o.peers.map((p) => (errors.has(p) ? o.failed(p, errors.get(p)!) : o.row(p, outputs.get(p)!))),
  );
}
