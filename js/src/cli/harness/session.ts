// The session a bench runs in: its work directory, the versions and the machine it reports,
// and what it shares across groups (the SIMD module, a bench of trials' scenario, opencv.js, the
// Python peers' process), each loaded once and released when the bench ends.
import { mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { createRequire } from 'node:module';
import { availableParallelism, loadavg, tmpdir } from 'node:os';
import path from 'node:path';
import { init, type LambdaTwist } from '../../solver.js';
import type { BenchProgress } from './harness.js';
import { packageRoot } from './native.js';
import { loadOpenCv, type OpenCv } from './opencvjs.js';
import { PythonPeers } from './python.js';
import type { Comparison } from './trial-report.js';

/** The machine a bench ran on, with its load average before and after. */
export type BenchMachine = {
  node: string;
  platform: string;
  cpu: string;
  cores: number;
  loadavg_start: number[];
  loadavg_end: number[];
};

/** Node, platform and CPU model of this machine (for the bench's outputs). */
export function machineInfo() {
  const cpu = (() => {
    try {
      return /model name\s*:\s*(.*)/.exec(readFileSync('/proc/cpuinfo', 'utf8'))?.[1] ?? '';
    } catch {
      return '';
    }
  })();
  return { node: process.version, platform: `${process.platform}-${process.arch}`, cpu, cores: availableParallelism() };
}

/** The version of an installed package, or undefined (versions are informative only). */
export function packageVersion(name: string): string | undefined {
  try {
    const file =
      name === 'lambdatwist'
        ? path.join(packageRoot, 'package.json')
        : createRequire(import.meta.url).resolve(`${name}/package.json`);
    return JSON.parse(readFileSync(file, 'utf8')).version;
  } catch {
    return undefined;
  }
}

/**
 * What one bench run holds: its work directory (removed at the end), the versions and the
 * machine it reports, and the peers it shares across groups, each loaded on first use:
 * opencv.js (its version then in `versions`) and the Python peers' process (stopped at the end).
 */
export class BenchSession {
  readonly work: string;
  readonly versions: Record<string, string>;
  readonly machine: BenchMachine;
  private cv?: Promise<OpenCv | string>;
  private python?: Promise<PythonPeers | string>;
  private readonly owned: { dispose(): void }[] = [];

  constructor(
    name: string,
    readonly progress?: BenchProgress,
  ) {
    this.versions = { lambdatwist: packageVersion('lambdatwist') ?? '?' };
    this.machine = { ...machineInfo(), loadavg_start: loadavg(), loadavg_end: [] };
    this.work = mkdtempSync(path.join(tmpdir(), `lambdatwist-${name}-`));
  }

  /** Disposed of when the session ends (wasm instances, scenarios). */
  own<T extends { dispose(): void }>(m: T): T {
    this.owned.push(m);
    return m;
  }

  /** The SIMD module, disposed of when the session ends. */
  async simd(): Promise<LambdaTwist> {
    return this.own(await init({ simd: true }));
  }

  /**
   * A bench's result in the order of its JSON: `head` (its seed, counts and scenario), the
   * machine and the versions, `groups` (its groups' rows under their key), the comparisons of
   * the groups.
   */
  result<Head extends object, Groups extends object>(
    head: Head,
    groups: Groups,
    compare: (groups: Groups) => Comparison[],
  ): Head & { machine: BenchMachine; versions: Record<string, string> } & Groups & { comparisons: Comparison[] } {
    return { ...head, machine: this.machine, versions: this.versions, ...groups, comparisons: compare(groups) };
  }

  opencv(): Promise<OpenCv | string> {
    this.cv ??= loadOpenCv().then((cv) => {
      if (typeof cv !== 'string') this.versions['opencv.js'] = packageVersion('@techstark/opencv-js') ?? '?';
      return cv;
    });
    return this.cv;
  }

  /** bench/pnp_peers.py --serve (the virtual environment made on first use), or why it cannot run. */
  pythonPeers(): Promise<PythonPeers | string> {
    this.python ??= PythonPeers.open(this.progress);
    return this.python;
  }

  /** opencv.js where it is wanted, else why not ('not requested'). */
  opencvIf(wanted: boolean): Promise<OpenCv | string> {
    return wanted ? this.opencv() : Promise.resolve('not requested');
  }

  /**
   * The Python peers' process where they are wanted, else why not ('not requested'); where it
   * runs, its versions go into `versions`: those named (by default Python's and OpenCV's), or all.
   */
  async pythonPeersIf(
    wanted: boolean,
    versions: readonly string[] | 'all' = ['python', 'opencv'],
  ): Promise<PythonPeers | string> {
    const server = wanted ? await this.pythonPeers() : 'not requested';
    if (typeof server === 'string') return server;
    if (versions === 'all') Object.assign(this.versions, server.versions);
    else for (const key of versions) this.versions[key] = server.versions[key];
    return server;
  }

  async close(): Promise<void> {
    const python = await this.python?.catch(() => undefined);
    if (python && typeof python !== 'string') python.stop();
    rmSync(this.work, { recursive: true, force: true });
    for (const m of this.owned) m.dispose();
    this.machine.loadavg_end = loadavg();
  }

  /**
   * Runs a bench of trials in a session: `body` gets the session, its scenario (made by
   * `scenario`, disposed of at the end), the SIMD module, and which solvers the options want.
   */
  static trials<Solver extends string, Scenario extends { dispose(): void }, T>(
    name: string,
    o: { progress?: BenchProgress; solvers: readonly Solver[] },
    scenario: () => Promise<Scenario>,
    body: (s: {
      session: BenchSession;
      scenario: Scenario;
      lt: LambdaTwist;
      want: (solver: Solver) => boolean;
    }) => Promise<T>,
  ): Promise<T> {
    return BenchSession.run(name, o.progress, async (session) => {
      const made = session.own(await scenario());
      const lt = await session.simd();
      return body({ session, scenario: made, lt, want: (solver) => o.solvers.includes(solver) });
    });
  }

  /** Runs `body` in a session, closed however `body` ends. */
  static async run<T>(name: string, progress: BenchProgress | undefined, body: (s: BenchSession) => Promise<T>) {
    const session = new BenchSession(name, progress);
    try {
      return await body(session);
    } finally {
      await session.close();
    }
  }
}
