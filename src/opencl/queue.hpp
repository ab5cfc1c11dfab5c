// The command queue of a device as the module's solvers use it: buffers, transfers and
// kernel launches, every call that waits for the device counted (host_syncs). Internal to
// the module.
#pragma once
#include <algorithm>
#include <cstddef>
#include <cstring>
#include <list>
#include <string>
#include <utility>
#include <vector>

#include "opencl/device.hpp"
#include "opencl/internal.hpp"

namespace runout::opencl {

struct Queue {
  const DeviceContext::Impl* c = nullptr;

  // `bytes` on the device (at least 8), the first `bytes` of `init` copied there
  cl_mem buffer(std::size_t bytes, const void* init = nullptr) const {
    constexpr std::size_t least = 8;
    unsigned char padded[least] = {};  // (the driver copies the whole buffer's size from `init`)
    if (init && bytes < least) {
      std::memcpy(padded, init, bytes);
      init = padded;
    }
    cl_int e = CL_SUCCESS;
    cl_mem b = c->api->CreateBuffer(c->context, CL_MEM_READ_WRITE | (init ? CL_MEM_COPY_HOST_PTR : 0),
                                    std::max(bytes, least), const_cast<void*>(init), &e);
    check(e, "clCreateBuffer");
    return b;
  }
  // Every blocking call waits for the queue: counted (host_syncs). Uploads that need no
  // wait (the discs, the parameters) are staged: copied into host memory kept until a
  // blocking call on the queue (this user's or another's of the same context) has come after
  // them, and written without waiting (the queue is in order: what comes after them sees
  // them).
  mutable long syncs = 0;
  mutable std::list<std::pair<long, std::vector<unsigned char>>> staged;  // (the context's waits then, bytes)
  void waited() const {
    ++syncs;
    ++c->waits;
    staged.clear();
  }
  void write(cl_mem b, const void* p, std::size_t bytes) const {
    if (!bytes) return;
    check(c->api->EnqueueWriteBuffer(c->queue, b, CL_TRUE, 0, bytes, p, 0, nullptr, nullptr), "clEnqueueWriteBuffer");
    waited();
  }
  void read(cl_mem b, void* p, std::size_t bytes) const {
    if (!bytes) return;
    check(c->api->EnqueueReadBuffer(c->queue, b, CL_TRUE, 0, bytes, p, 0, nullptr, nullptr), "clEnqueueReadBuffer");
    c->read_bytes += (long long)bytes;
    waited();
  }
  // a read that does not wait: `p` must outlive the next blocking call
  void read_later(cl_mem b, void* p, std::size_t bytes, std::size_t offset = 0) const {
    if (!bytes) return;
    check(c->api->EnqueueReadBuffer(c->queue, b, CL_FALSE, offset, bytes, p, 0, nullptr, nullptr), "clEnqueueReadBuffer");
    c->read_bytes += (long long)bytes;
  }
  // a device-to-device copy of `bytes`, queued (no wait)
  void copy(cl_mem from, cl_mem to, std::size_t bytes) const {
    if (bytes) check(c->api->EnqueueCopyBuffer(c->queue, from, to, 0, 0, bytes, 0, nullptr, nullptr), "clEnqueueCopyBuffer");
  }
  void finish() const {
    check(c->api->Finish(c->queue), "clFinish");
    waited();
  }
  void stage(cl_mem b, const void* p, std::size_t bytes) const {
    if (!bytes) return;
    while (!staged.empty() && staged.front().first < c->waits) staged.pop_front();  // (read by the device)
    const auto* s = static_cast<const unsigned char*>(p);
    staged.emplace_back(c->waits, std::vector<unsigned char>(s, s + bytes));
    check(c->api->EnqueueWriteBuffer(c->queue, b, CL_FALSE, 0, bytes, staged.back().second.data(), 0, nullptr, nullptr),
          "clEnqueueWriteBuffer");
  }
  cl_kernel kernel(const Program& p, const char* name) const {
    cl_int e = CL_SUCCESS;
    cl_kernel k = c->api->CreateKernel(p.impl().program, name, &e);
    check(e, ("clCreateKernel(" + std::string(name) + ")").c_str());
    return k;
  }
  // `items` work items in groups of `local` (rounded up to whole groups: the kernel skips the
  // excess)
  void launch_1d(cl_kernel k, std::size_t items, const char* what, std::size_t local = 64) const {
    if (items == 0) return;
    const size_t global = (items + local - 1) / local * local;
    check(c->api->EnqueueNDRangeKernel(c->queue, k, 1, nullptr, &global, &local, 0, nullptr, nullptr), what);
  }
  template <class... A>
  void args(cl_kernel k, const A&... a) const {
    cl_uint i = 0;
    (check(c->api->SetKernelArg(k, i++, sizeof(A), &a), "clSetKernelArg"), ...);
  }
};

}  // namespace runout::opencl
