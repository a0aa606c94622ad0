#pragma once
// How the writers store their floating-point arrays (run.output.precision and
// run.output.compression of the run config).

namespace wurster::io {

/// Storage options of ParticleWriter and GridWriter; the defaults keep every value exactly.
struct OutputOptions {
  /// Float arrays (positions, velocities, fields; not the frame times) as 32-bit IEEE
  /// floats, rounded to nearest: about 7 significant digits, half the bytes. Readers get
  /// them converted back to double by HDF5 (H5T_NATIVE_DOUBLE) or as float32 (h5py).
  bool single_precision = false;
  /// gzip (deflate) level 1-9 for every growing dataset, after the byte-shuffle filter;
  /// 0: none. Lossless; costs CPU time per frame.
  int compression = 0;
  /// ParticleWriter only: store /particles/velocity. false: the file has no velocity
  /// dataset, the frames' velocity spans are not read and the .xmf lists no velocity
  /// (wurster-analyze then draws no velocity map). GridWriter ignores it.
  bool particle_velocity = true;
};

}  // namespace wurster::io
