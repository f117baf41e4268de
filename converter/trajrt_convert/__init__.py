"""trajrt-convert: Trajectron++ checkpoints (model_registrar-*.pt + config.json) to .trajrt files."""

CONVERTER_VERSION = "0.1.0"
SCHEMA_VERSION = 2  # must equal kSchemaVersion in graph/internal/trajrt/schema_version.h
FILE_IDENTIFIER = b"TRJT"
