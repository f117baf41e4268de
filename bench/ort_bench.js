#!/usr/bin/env node
// node bench/ort_bench.js --model M.onnx --inputs IN.bin [--iterations K] [--warmup W]
//                         [--threads 2] [--write-outputs OUT.bin] [--async]
// Times an exported trajrt ONNX graph with onnxruntime-node (CPU EP, graph optimizations
// all, intraOpNumThreads T) on a tensor file in the "trajrt-bench-inputs-1" format
// (converter/trajrt_convert/bench_io.py); feeds the tensors whose names the graph takes.
// Prints one JSON line: median_us, p99_us, iterations, ... With --write-outputs it writes
// the outputs of one run in the same format (for the numerical checks).
// Timing uses the binding's synchronous run() (the public async run() wraps the same call
// in setImmediate + a Promise, which adds tens of microseconds per call); --async uses it.
// Resolve onnxruntime-node with NODE_PATH=<dir>/node_modules.
'use strict';
const fs = require('fs');

function parseArgs(argv) {
  const a = {iterations: 200, warmup: -1, threads: 2, async: false};
  for (let i = 2; i < argv.length; ++i) {
    const k = argv[i];
    if (k === '--async') { a.async = true; continue; }
    const v = argv[++i];
    if (v === undefined) throw new Error(`${k} needs a value`);
    if (k === '--model') a.model = v;
    else if (k === '--inputs') a.inputs = v;
    else if (k === '--iterations') a.iterations = parseInt(v, 10);
    else if (k === '--warmup') a.warmup = parseInt(v, 10);
    else if (k === '--threads') a.threads = parseInt(v, 10);
    else if (k === '--write-outputs') a.writeOutputs = v;
    else throw new Error(`unknown option ${k}`);
  }
  if (!a.model || !a.inputs) throw new Error('--model and --inputs are required');
  if (a.warmup < 0) a.warmup = Math.max(5, Math.floor(a.iterations / 10));
  return a;
}

function readTensors(path) {
  const raw = fs.readFileSync(path);
  const nl = raw.indexOf(10);
  const header = JSON.parse(raw.subarray(0, nl).toString('utf8'));
  const base = nl + 1;
  const out = {};
  for (const t of header.tensors) {
    const bytes = raw.subarray(base + t.offset, base + t.offset + t.bytes);
    const copy = new ArrayBuffer(t.bytes);  // aligned copy
    new Uint8Array(copy).set(bytes);
    const data = t.dtype === 'int64' ? new BigInt64Array(copy) : new Float32Array(copy);
    out[t.name] = {dtype: t.dtype, shape: t.shape, data};
  }
  return {header, tensors: out};
}

function writeTensors(path, tensors, extra) {
  const entries = [];
  const blobs = [];
  let offset = 0;
  for (const [name, t] of Object.entries(tensors)) {
    const buf = Buffer.from(t.data.buffer, t.data.byteOffset, t.data.byteLength);
    const dtype = t.type === 'int64' ? 'int64' : 'float32';
    entries.push({name, dtype, shape: t.dims.map(Number), offset, bytes: buf.length});
    blobs.push(buf);
    offset += buf.length;
  }
  const header = Object.assign({format: 'trajrt-bench-inputs-1'}, extra, {tensors: entries});
  fs.writeFileSync(path, Buffer.concat([Buffer.from(JSON.stringify(header) + '\n'), ...blobs]));
}

async function main() {
  const args = parseArgs(process.argv);
  const ort = require('onnxruntime-node');
  const options = {executionProviders: ['cpu'], intraOpNumThreads: args.threads, interOpNumThreads: 1,
                   graphOptimizationLevel: 'all', executionMode: 'sequential'};
  const session = await ort.InferenceSession.create(args.model, options);
  const {tensors, header} = readTensors(args.inputs);
  const feeds = {};
  for (const name of session.inputNames) {
    const t = tensors[name];
    if (!t) throw new Error(`${args.inputs} has no tensor '${name}' that ${args.model} takes`);
    feeds[name] = new ort.Tensor(t.dtype, t.data, t.shape);
  }
  const fetches = {};
  for (const name of session.outputNames) fetches[name] = null;

  // The synchronous binding call behind session.run() (see the header comment).
  let run = async () => session.run(feeds);
  let mode = 'async';
  if (!args.async) {
    try {
      const {binding} = require('onnxruntime-node/dist/binding');
      const direct = new binding.InferenceSession();
      await direct.loadModel(args.model, options);
      direct.run(feeds, fetches, {});
      run = () => direct.run(feeds, fetches, {});
      mode = 'sync-binding';
    } catch (e) {
      process.stderr.write(`ort_bench: synchronous binding unavailable (${e.message}); timing session.run()\n`);
    }
  }
  if (args.writeOutputs) {
    const res = await session.run(feeds);
    writeTensors(args.writeOutputs, res, {engine: 'onnxruntime-node', model: args.model, agents: header.agents});
  }
  // 0.5 s of calls before the counted warm-up, as `trajrt bench` does (its kSettle: a
  // process's second thread runs slowly for its first 0.1-0.3 s on this kind of VM).
  for (const until = process.hrtime.bigint() + 500000000n; process.hrtime.bigint() < until;) await run();
  const us = [];
  for (let i = 0; i < args.warmup + args.iterations; ++i) {
    const a = process.hrtime.bigint();
    await run();
    const b = process.hrtime.bigint();
    if (i >= args.warmup) us.push(Number(b - a) / 1000);
  }
  us.sort((x, y) => x - y);
  const median = us[Math.floor(us.length / 2)];
  const p99 = us[Math.min(us.length - 1, Math.floor(0.99 * us.length))];
  const agents = tensors.node_history_st ? tensors.node_history_st.shape[0] : 1;
  const version = require('onnxruntime-node/package.json').version;
  console.log(JSON.stringify({engine: 'onnxruntime-node', version, run: mode, threads: args.threads,
                              agents, median_us: median, p99_us: p99, median_us_per_agent: median / agents,
                              iterations: us.length}));
}

main().catch((e) => {
  process.stderr.write(`ort_bench: ${e.stack || e}\n`);
  process.exit(1);
});
