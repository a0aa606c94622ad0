#pragma once
// Ranks as threads of one process (tests of the decomposed nodes without MPI): a
// ThreadGroup of n ranks, and one ThreadCommunicator per rank, each used by its own thread.
// Every collective passes through slots and a barrier; reductions fold in rank order on
// every rank, so every rank gets the same result. std only.

#include <algorithm>
#include <barrier>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "wurster/parallel/communicator.hpp"

namespace wurster::parallel {

/// What the ranks of one group share: a slot per (from, to) pair and a barrier.
struct ThreadGroup {
  explicit ThreadGroup(int n)
      : size(n),
        barrier(n),
        slots(static_cast<std::size_t>(n) * static_cast<std::size_t>(n)),
        values(static_cast<std::size_t>(n)) {}
  int size;
  std::barrier<> barrier;
  std::vector<Bytes> slots;                 // slots[from * size + to]
  std::vector<std::vector<double>> values;  // per rank, for the reductions
};

/// One rank of a ThreadGroup.
class ThreadCommunicator final : public Communicator {
 public:
  ThreadCommunicator(ThreadGroup& g, int rank) : g_(g), rank_(rank) {}
  [[nodiscard]] int rank() const override { return rank_; }
  [[nodiscard]] int size() const override { return g_.size; }
  [[nodiscard]] std::vector<Bytes> exchange(const std::vector<Bytes>& send) override {
    const auto n = static_cast<std::size_t>(g_.size);
    const auto me = static_cast<std::size_t>(rank_);
    for (std::size_t r = 0; r < n; ++r) g_.slots[me * n + r] = send[r];
    g_.barrier.arrive_and_wait();
    std::vector<Bytes> out(n);
    for (std::size_t r = 0; r < n; ++r) out[r] = g_.slots[r * n + me];
    g_.barrier.arrive_and_wait();
    return out;
  }
  /// As exchange(); a buffer of another size than recv[r] is a std::runtime_error (as
  /// MpiCommunicator's truncation error), thrown after the collective.
  [[nodiscard]] std::vector<Bytes> exchange_known(const std::vector<Bytes>& send,
                                                  const std::vector<std::size_t>& recv) override {
    auto out = exchange(send);
    for (std::size_t r = 0; r < out.size(); ++r) {
      if (out[r].size() != recv[r]) {
        throw std::runtime_error("exchange_known: rank " + std::to_string(rank_) + " got " +
                                 std::to_string(out[r].size()) + " bytes from rank " +
                                 std::to_string(r) + ", expected " + std::to_string(recv[r]));
      }
    }
    return out;
  }
  [[nodiscard]] std::vector<Bytes> gather(const Bytes& mine) override {
    std::vector<Bytes> send(static_cast<std::size_t>(g_.size));
    send[0] = mine;
    auto all = exchange(send);
    return rank_ == 0 ? all : std::vector<Bytes>{};
  }
  void sum(std::span<double> v) override {
    reduce(v, [](double a, double b) { return a + b; });
  }
  void min(std::span<double> v) override {
    reduce(v, [](double a, double b) { return std::min(a, b); });
  }
  void max(std::span<double> v) override {
    reduce(v, [](double a, double b) { return std::max(a, b); });
  }

 private:
  template <class Op>
  void reduce(std::span<double> v, Op op) {
    g_.values[static_cast<std::size_t>(rank_)].assign(v.begin(), v.end());
    g_.barrier.arrive_and_wait();
    for (std::size_t k = 0; k < v.size(); ++k) {
      double x = g_.values[0][k];  // every rank folds in rank order: the same result
      for (std::size_t r = 1; r < g_.values.size(); ++r) x = op(x, g_.values[r][k]);
      v[k] = x;
    }
    g_.barrier.arrive_and_wait();
  }
  ThreadGroup& g_;
  int rank_;
};

}  // namespace wurster::parallel
