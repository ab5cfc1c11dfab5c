// The grains' state on the OpenCL device and the neighbour list built there: the parts of
// opencl::DeviceGrains (device_grains.cpp) that hold the grains' buffers and bin the grains
// into a uniform grid to build, as dem::step does on the host, the list of candidate pairs and
// walls with their history carried (kernels/dem.cl's nb_*). Internal to the module.
#pragma once
#include <array>
#include <cstddef>
#include <memory>
#include <vector>

#include "dem/dem.hpp"
#include "opencl/device.hpp"
#include "opencl/queue.hpp"

namespace runout::opencl {

inline constexpr std::size_t kScanGroup = 256;  // kernels/dem.cl: SCAN_WG

// the grains on the device as every kernel of dem.cl reads them
struct GrainBuffers : Queue {
  dem::Model model;
  dem::State s;  // the host's copy: what the device does not keep, and what state() reads back
  std::unique_ptr<Program> program;  // (released after every kernel made from it)
  int n = 0, nwalls = 0;
  // per grain: S x, y, vx, vy, omega, angle (n each); H what the contacts read (8 a grain,
  // kernels/dem.cl); mass; X0 the positions the list was built from (x then y)
  cl_mem S = nullptr, H = nullptr, mass = nullptr, X0 = nullptr;
  // the walls (ax, ay, bx, by each), which of them are on, the step's constants (D_*)
  cl_mem walls = nullptr, active = nullptr, params = nullptr;

  GrainBuffers() = default;
  GrainBuffers(const GrainBuffers&) = delete;
  GrainBuffers& operator=(const GrainBuffers&) = delete;
  ~GrainBuffers();
  void release(cl_mem& b);
  template <class T>
  void put(cl_mem b, const std::vector<T>& v) const {
    stage(b, v.data(), v.size() * sizeof(T));
  }
};

// the neighbour list on the device and its build
struct GrainList : GrainBuffers {
  cl_kernel nb_zero = nullptr, nb_bin = nullptr, nb_scan = nullptr, nb_place = nullptr, nb_count = nullptr,
            nb_fill = nullptr, nb_count_j = nullptr, nb_place_j = nullptr, nb_sort_j = nullptr, nb_check = nullptr;
  // A neighbour list: pairs, walls, and each grain's share of them. Two: the one the steps
  // use, and the one a build fills from it (the history carried), then swapped.
  struct List {
    cl_mem pi = nullptr, pj = nullptr, cn = nullptr, xi = nullptr, roll = nullptr, j_pairs = nullptr;
    cl_mem wi = nullptr, ww = nullptr, wcn = nullptr, wxi = nullptr, wroll = nullptr;
    cl_mem i_start = nullptr, j_start = nullptr, w_start = nullptr;  // n + 1 each
    std::size_t pair_cap = 0, wall_cap = 0;  // what the buffers hold
    std::size_t np = 0, nw = 0;              // what they have
    std::array<cl_mem*, 14> all() {
      return {&pi, &pj, &cn, &xi, &roll, &j_pairs, &wi, &ww, &wcn, &wxi, &wroll, &i_start, &j_start, &w_start};
    }
  };
  List L, spare;
  bool list_on_host = true;  // s.contacts holds the device's list (not built there since)
  cl_mem F = nullptr, WF = nullptr, kind = nullptr;  // the contacts' forces (pairs, walls), sized with the list
  std::size_t f_cap = 0, wf_cap = 0;
  // the grid the device builds the list on: origin and cell (grid), cells per side; per grain
  // its cell and the grains by cell
  cl_mem grid = nullptr, cell = nullptr, c_count = nullptr, c_start = nullptr, sorted = nullptr;
  cl_mem np_of = nullptr, nw_of = nullptr, j_count = nullptr, flags = nullptr;
  int gnx = 1, gny = 1;

  ~GrainList();
  // the build's kernels from `program` and its buffers for n grains
  void make_list();
  void make_grid();
  void ensure(List& l, std::size_t np, std::size_t nw);
  void upload_list();
  bool rebuild();
  bool stale();
  void queue_check();
  void zero(cl_mem b, cl_int m);
  void scan(cl_mem in, cl_int m, cl_mem out);
};

}  // namespace runout::opencl
