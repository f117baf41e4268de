"""trajrt-convert CKPT CONFIG --env eth_ucy|nuscenes|ENV.json -o OUT.trajrt
trajrt-convert CKPT CONFIG --env eth_ucy --export-onnx OUT.onnx [--onnx-variant plain|hoisted|gathered]
               [--onnx-output modes|ml|samples] [--samples 20]

Converts a Trajectron++ model registrar checkpoint and its config.json into a .trajrt file,
or (--export-onnx) writes the same computation as an ONNX graph for peer comparisons.
"""
import argparse
import sys

from .convert import convert, ConversionError


def main(argv=None):
    p = argparse.ArgumentParser(
        prog="trajrt-convert",
        description="Convert a Trajectron++ checkpoint (model_registrar-*.pt + config.json) to a .trajrt model file.")
    p.add_argument("inputs", nargs="+", metavar="FILE",
                   help="CKPT CONFIG (the checkpoint and its config.json); with --random-init only CONFIG")
    p.add_argument("--env", required=True,
                   help="environment preset (eth_ucy, nuscenes) or a JSON file with dt, node_types, "
                        "standardization, attention_radius (and robot_type)")
    p.add_argument("-o", "--output", help="output .trajrt file (required unless --export-onnx)")
    p.add_argument("--random-init", action="store_true",
                   help="write seeded random weights for CONFIG instead of reading a checkpoint")
    p.add_argument("--seed", type=int, default=0, help="seed for --random-init (default 0)")
    p.add_argument("--dump-tensors", metavar="FILE",
                   help="also write every tensor as a TRJDUMP1 file (for the bit-exactness tests)")
    p.add_argument("--export-onnx", metavar="OUT.onnx",
                   help="write an ONNX graph of the pedestrian (single-integrator) model instead, batched "
                        "over N agents (converter/trajrt_convert/onnx_export.py)")
    p.add_argument("--onnx-variant", choices=("plain", "hoisted", "gathered"), default="hoisted",
                   help="plain: the original graph as written; hoisted: z/x parts of the GRU input "
                        "computed once per row, fused GMM heads (default hoisted); gathered: hoisted "
                        "as trajrt hoists it, z as a gather of W_z rows with the biases folded in, "
                        "W_x x once per agent, only the action term per step, one fused head")
    p.add_argument("--onnx-output", choices=("modes", "ml", "samples"), default="modes",
                   help="rows decoded per agent: all latent modes, the most likely z, or samples")
    p.add_argument("--samples", type=int, default=20, help="samples per agent for --onnx-output samples")
    p.add_argument("-q", "--quiet", action="store_true", help="print nothing on success")
    args = p.parse_args(argv)

    if args.random_init:
        if len(args.inputs) != 1:
            p.error("with --random-init give only CONFIG")
        ckpt, config = None, args.inputs[0]
    else:
        if len(args.inputs) != 2:
            p.error("give CKPT and CONFIG")
        ckpt, config = args.inputs
    if args.export_onnx:
        if args.random_init:
            p.error("--export-onnx needs a checkpoint, not --random-init")
        if args.samples < 1:
            p.error("--samples must be at least 1")
        from .onnx_export import export_onnx
        try:
            info = export_onnx(ckpt, config, args.env, args.export_onnx, variant=args.onnx_variant,
                               output=args.onnx_output, samples=args.samples)
        except ConversionError as e:
            print(f"trajrt-convert: error: {e}", file=sys.stderr)
            return 1
        if not args.quiet:
            print(f"wrote {args.export_onnx}: ONNX {info['variant']}, output {info['output']} "
                  f"({info['rows_per_agent']} rows per agent), inputs {', '.join(info['inputs'])}")
        if not args.output:
            return 0
    elif not args.output:
        p.error("-o/--output is required (unless --export-onnx)")
    try:
        summary = convert(ckpt, config, args.env, args.output, seed=args.seed if args.random_init else None,
                          dump_path=args.dump_tensors)
    except ConversionError as e:
        print(f"trajrt-convert: error: {e}", file=sys.stderr)
        return 1
    if not args.quiet:
        print(f"wrote {args.output}: {summary['bytes']} bytes, agent types {', '.join(summary['agents'])}, "
              f"{summary['inference_params']} inference parameters "
              f"({summary['total_params']} with training-only)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
