// The ABI's one table (wasm/abi.json): the generated C++ and TypeScript sides are current, a
// change to the table changes them, and the package's constants are the table's.
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { describe, expect, it } from 'vitest';
import { P3P_STATUS, POSE_CENTER, POSE_DOUBLES, POSE_Q, POSE_T } from '../../dist/index.js';
import {
  CALIB_ESTIMATE,
  CALIB_SCORE,
  MARKER_RESULT,
  MARKER_SCORE,
  MARKER_TRIAL,
  TRACK_ESTIMATE,
  TRACK_FRAME,
} from '../../dist/eval/index.js';
import { root } from './helpers.js';

// @ts-expect-error: a plain .mjs module without types
const gen = await import('../../scripts/gen-abi.mjs');
const table = JSON.parse(readFileSync(path.join(root, 'wasm', 'abi.json'), 'utf8'));

describe('ABI table (wasm/abi.json)', () => {
  it('wasm/abi.hpp and js/src/abi.ts are what the table gives', () => {
    for (const [file, text] of Object.entries(gen.generated(table) as Record<string, string>)) {
      expect(readFileSync(file, 'utf8'), path.relative(root, file)).toBe(text);
    }
  });

  it('a changed table changes both sides', () => {
    const changed = structuredClone(table);
    changed.enums.pnp_status.values.push('new_status');
    changed.layouts.pose.push('extra');
    const now = gen.generated(table) as Record<string, string>;
    const then = gen.generated(changed) as Record<string, string>;
    expect(then[gen.ABI_HPP]).not.toBe(now[gen.ABI_HPP]);
    expect(then[gen.ABI_HPP]).toContain('PnPStatus::new_status');
    expect(then[gen.ABI_TS]).toContain("'new_status'");
    expect(then[gen.ABI_TS]).toContain('doubles: 20');
  });

  it("the package's constants are the table's", () => {
    expect([...P3P_STATUS]).toEqual(table.enums.p3p_status.values);
    const pose = gen.fields(table.layouts.pose);
    const at = (name: string) => pose.fields.find((f: { name: string }) => f.name === name).offset;
    expect([POSE_T, POSE_Q, POSE_CENTER, POSE_DOUBLES]).toEqual([at('t'), at('q'), at('center'), pose.size]);
    // The evaluation API's record layouts: every field's offset and the size, as the table has them.
    const layout = (name: string) => {
      const { fields, size } = gen.fields(table.layouts[name]);
      return {
        ...Object.fromEntries(fields.map((f: { name: string; offset: number }) => [f.name, f.offset])),
        doubles: size,
      };
    };
    const exported = {
      marker_trial: MARKER_TRIAL,
      marker_result: MARKER_RESULT,
      marker_score: MARKER_SCORE,
      track_frame: TRACK_FRAME,
      track_estimate: TRACK_ESTIMATE,
      calib_estimate: CALIB_ESTIMATE,
      calib_score: CALIB_SCORE,
    };
    for (const [name, value] of Object.entries(exported)) expect(value, name).toEqual(layout(name));
  });
});
