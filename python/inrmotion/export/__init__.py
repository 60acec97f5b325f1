"""The model folder the browser loads (docs/artifacts.md): ONNX decoders (INR and ACTOR), the GMM files, skeleton,
real samples and manifest, written atomically by `inrmotion export`; the Python → TypeScript test vectors; and the
native decode benchmark."""
