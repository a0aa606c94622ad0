// Exchange benchmark: round-trips the state of N particles (id, position, velocity,
// diameter, density: 64 bytes each) between two processes through the real transport
// (ZeroMQ over ipc and tcp loopback, protobuf envelope, validation on receipt), and reports
// ms per exchange and MB/s beside a plain memcpy of the same bytes; with the same-host
// shared-memory path for the arrays (the default) and without it (frames only).
// --busy-ms B: the echoing process computes (spins) B ms before each reply, like a node
// advancing its solver; the reported round trip has B taken off, so it is the transport's
// share as the coupler measures it (round trip minus the node's busy time).
//   exchange_bench [--particles N] [--iterations K] [--busy-ms B] [--csv FILE]
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <exception>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <numeric>
#include <vector>

#include "wurster/transport/channel.hpp"
#include "wurster/transport/keys.hpp"

namespace v1 = wurster::v1;
namespace wt = wurster::transport;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

namespace {

v1::Envelope make_state(std::uint32_t n) {
  v1::Envelope env;
  auto* s = env.mutable_particle_state();
  s->set_count(n);
  s->mutable_id()->Reserve(static_cast<int>(n));
  for (std::uint32_t i = 0; i < n; ++i) {
    s->add_id(i);
    s->add_diameter(1.75e-3);
    s->add_density(1500);
    for (int d = 0; d < 3; ++d) {
      s->add_position(1e-3 * i + d);
      s->add_velocity(0.1 * d - 1e-4 * i);
    }
  }
  return env;
}

// `security`: CURVE keys; without them tcp runs plain (the bench measures both).
wt::ChannelOptions opts(v1::Role role, const char* name, bool shared,
                        const wt::Security& security = {}) {
  wt::ChannelOptions o;
  o.role = role;
  o.name = name;
  o.shared_memory = shared;
  o.security = security;
  o.insecure_tcp = !security.enabled();
  return o;
}

// Child: echoes every particle_state back until shutdown, after `busy_ms` of spinning.
int echo_node(const std::string& endpoint, bool shared, double busy_ms,
              const wt::Security& security) {
  auto node = wt::connect_node(endpoint, opts(v1::ROLE_DEM, "bench-node", shared, security));
  v1::Envelope hello;
  hello.mutable_hello()->set_role(v1::ROLE_DEM);
  node->send(hello);
  while (true) {
    auto m = node->recv(10s);
    if (!m || m->has_shutdown()) {
      return 0;
    }
    const auto until = Clock::now() + std::chrono::duration<double, std::milli>(busy_ms);
    while (Clock::now() < until) {
    }
    node->send(std::move(*m));
  }
}

struct Result {
  double ms_mean, ms_min, mb_per_s, memcpy_ms, memcpy_mb_per_s;
  std::size_t bytes;
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

Result run(const std::string& endpoint, bool shared, bool curve, std::uint32_t n, int iterations,
           double busy_ms) {
  wt::Security hub_keys, node_keys;
  if (curve) {
    const auto keys = wt::generate_run_keys({v1::ROLE_DEM});
    hub_keys =
        wt::parse_key_file(wt::key_file_text(keys, v1::ROLE_COUPLER), "bench", v1::ROLE_COUPLER);
    node_keys = wt::parse_key_file(wt::key_file_text(keys, v1::ROLE_DEM), "bench", v1::ROLE_DEM);
  }
  auto hub = wt::bind_hub(endpoint, opts(v1::ROLE_COUPLER, "bench-hub", shared, hub_keys));
  const std::string ep = hub->endpoint();
  const pid_t pid = fork();
  if (pid == 0) {
    _exit(echo_node(ep, shared, busy_ms, node_keys));
  }
  auto hello = hub->recv(10s);
  if (!hello) {
    throw std::runtime_error("bench node did not connect");
  }
  const std::string peer = hello->peer;
  const v1::Envelope state = make_state(n);
  const std::size_t bytes = state.ByteSizeLong();
  std::vector<double> ms;
  for (int k = 0; k < iterations + 2; ++k) {
    const auto t0 = Clock::now();
    hub->send(peer, state);
    auto back = hub->recv(30s);
    const auto t1 = Clock::now();
    if (!back || back->env.particle_state().count() != n) {
      throw std::runtime_error("bad echo");
    }
    if (k >= 2) {  // the first two warm up allocators and connections
      ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count() - busy_ms);
    }
  }
  v1::Envelope bye;
  bye.mutable_shutdown()->set_reason("done");
  hub->send(peer, bye);
  int st = 0;
  waitpid(pid, &st, 0);

  // The same bytes, copied there and back in memory.
  std::vector<char> a(bytes, 1), b(bytes);
  std::vector<double> cp;
  for (int k = 0; k < iterations; ++k) {
    const auto t0 = Clock::now();
    std::memcpy(b.data(), a.data(), bytes);
    std::memcpy(a.data(), b.data(), bytes);
    cp.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  }
  Result r{};
  r.bytes = bytes;
  r.ms_mean = median(ms);
  r.ms_min = *std::min_element(ms.begin(), ms.end());
  r.mb_per_s = 2.0 * static_cast<double>(bytes) / 1e6 / (r.ms_mean / 1e3);
  r.memcpy_ms = median(cp);
  r.memcpy_mb_per_s = 2.0 * static_cast<double>(bytes) / 1e6 / (r.memcpy_ms / 1e3);
  return r;
}

int run(int argc, char** argv) {
  std::uint32_t n = 100'000;
  int iterations = 30;
  double busy_ms = 0.0;
  std::string csv;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--particles") {
      n = static_cast<std::uint32_t>(std::stoul(argv[i + 1]));
    } else if (a == "--iterations") {
      iterations = std::stoi(argv[i + 1]);
    } else if (a == "--csv") {
      csv = argv[i + 1];
    } else if (a == "--busy-ms") {
      busy_ms = std::stod(argv[i + 1]);
    } else {
      std::cerr << "usage: exchange_bench [--particles N] [--iterations K] [--busy-ms B] "
                   "[--csv FILE]\n";
      return 2;
    }
  }
  std::ofstream out;
  if (!csv.empty()) {
    out.open(csv);
    out << "transport,particles,bytes_per_message,ms_per_round_trip_median,ms_min,mb_per_s,"
           "memcpy_ms,memcpy_mb_per_s,ratio_to_memcpy\n";
  }
  const std::string ipc = "ipc:///tmp/wurster-bench-" + std::to_string(getpid()) + ".sock";
  struct Case {
    const char* label;
    const char* csv_label;  // no commas
    std::string endpoint;
    bool shared;
    bool curve;  // CURVE keys (encrypted, as `wurster run` over tcp)
  };
  const Case cases[] = {
      {"ipc, shared memory", "ipc_shared_memory", ipc, true, false},
      {"ipc, frames only", "ipc_frames", ipc, false, false},
      {"tcp, frames only", "tcp_frames", "tcp://127.0.0.1:0", false, false},
      {"tcp with keys (CURVE), frames only", "tcp_curve_frames", "tcp://127.0.0.1:0", false, true}};
  for (const auto& [label, csv_label, ep, shared, curve] : cases) {
    const Result r = run(ep, shared, curve, n, iterations, busy_ms);
    std::cout << std::fixed << std::setprecision(2) << label << ": " << n << " particles, "
              << static_cast<double>(r.bytes) / 1e6 << " MB per message; round trip " << r.ms_mean
              << " ms (median, min " << r.ms_min << "), " << r.mb_per_s
              << " MB/s; memcpy of the same bytes there and back " << std::setprecision(3)
              << r.memcpy_ms << " ms (" << std::setprecision(0) << r.memcpy_mb_per_s
              << " MB/s); transport/memcpy time ratio " << std::setprecision(1)
              << r.ms_mean / r.memcpy_ms << "\n";
    if (out) {
      out << csv_label << "," << n << "," << r.bytes << "," << r.ms_mean << "," << r.ms_min << ","
          << r.mb_per_s << "," << r.memcpy_ms << "," << r.memcpy_mb_per_s << ","
          << r.ms_mean / r.memcpy_ms << "\n";
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {  // a bad number on the command line, a failed socket
    std::cerr << "exchange_bench: " << e.what() << "\n";
    return 1;
  }
}
