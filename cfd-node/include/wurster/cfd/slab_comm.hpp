#pragma once
// What the fv kernel needs from the other ranks of a slab-decomposed run
// (docs/parallel-cfd.md, stage 2): its window of planes, the halo exchange of double arrays
// on planes and the reductions. The kernel sees only this interface (std only);
// CommunicatorSlabs (slab_halo.hpp, over libs/parallel's Communicator: MPI ranks, or the
// threads of a test) implements it for several ranks, OneSlab for one process.

#include <cstddef>
#include <span>
#include <vector>

#include "wurster/cfd/slab_decomposition.hpp"

namespace wurster::cfd {

/// One array laid out in planes of the window: plane p of the grid at
/// data[(p - window.lo) * per_plane ...]. A cell field has window.planes() planes, a field of
/// z-faces one more (the face plane window.hi, which no exchange touches).
struct PlaneField {
  double* data = nullptr;
  std::size_t per_plane = 0;
};

class SlabComm {
 public:
  SlabComm() = default;
  SlabComm(const SlabComm&) = delete;
  SlabComm& operator=(const SlabComm&) = delete;
  virtual ~SlabComm() = default;
  [[nodiscard]] virtual int rank() const = 0;
  [[nodiscard]] virtual int size() const = 0;
  /// The planes this rank owns and holds (slab_window of the grid's n_z planes).
  [[nodiscard]] virtual const SlabWindow& window() const = 0;
  /// Overwrites the ghost planes of every field (the window's planes outside its own) with
  /// their owners' values. Collective: every rank calls it with the same fields in the same
  /// order.
  virtual void exchange(std::span<const PlaneField> fields) = 0;
  /// The owned planes of every rank, in order: on rank 0 the whole grid's n_z * per_plane
  /// values; empty elsewhere. Collective.
  [[nodiscard]] virtual std::vector<double> gather(const double* data, std::size_t per_plane) = 0;
  /// Element-wise sum, minimum and maximum over the ranks, in place (the same on every rank).
  /// Collective.
  virtual void sum(std::span<double> values) = 0;
  virtual void min(std::span<double> values) = 0;
  virtual void max(std::span<double> values) = 0;
};

/// The whole grid on one process: no ghosts, nothing to exchange, reductions keep the values.
class OneSlab final : public SlabComm {
 public:
  explicit OneSlab(int n_z) : window_(slab_window(n_z, 1, 0, 0)) {}
  [[nodiscard]] int rank() const override { return 0; }
  [[nodiscard]] int size() const override { return 1; }
  [[nodiscard]] const SlabWindow& window() const override { return window_; }
  void exchange(std::span<const PlaneField> /*fields*/) override {}
  [[nodiscard]] std::vector<double> gather(const double* data, std::size_t per_plane) override {
    return {data, data + per_plane * static_cast<std::size_t>(window_.n_z)};
  }
  void sum(std::span<double> /*values*/) override {}
  void min(std::span<double> /*values*/) override {}
  void max(std::span<double> /*values*/) override {}

 private:
  SlabWindow window_;
};

}  // namespace wurster::cfd
