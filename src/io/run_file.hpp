// run.h5: what a run keeps (schema in docs/run-h5.md), and run.xdmf beside it for ParaView.
//
//   /config                       resolved TOML (string); attributes version, git_hash
//   /series/<column>              extendible 1D float64, one value per series row; attribute units
//   /frames/NNNNNN                one group per saved snapshot; attributes t (s), t_over_tau_c,
//                                 step, runout (m), tau_c (s), ...
//   /frames/NNNNNN/particles/*    x, y, r, vx, vy, angle, omega (SI), layer
//   /frames/NNNNNN/fields/*       ux, uy, pressure, vorticity, speed, solid: float32 (ny, nx),
//                                 chunked, gzip; grid attributes x0, y0, dx, dy on the group
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "io/h5.hpp"
#include "snapshot/snapshot.hpp"

namespace runout::io {

// SI unit of a series column by its name ("1" for dimensionless, "" when unknown)
std::string series_units(const std::string& column);

class RunFile {
 public:
  // a new run.h5 (replacing any) with /config; the series columns come with the first rows
  static RunFile create(const std::string& path, const std::string& config_toml, const std::string& version,
                        const std::string& git_hash);
  // an existing run.h5 continued by a resumed run: series rows beyond `rows` and frames from
  // index `frames` on (written after the checkpoint) are dropped. When the file cannot be
  // opened (the kill hit it mid-write) it is moved aside to run.h5.damaged and made anew, and
  // `notes` says so.
  static RunFile resume(const std::string& path, const std::string& config_toml, const std::string& version,
                        const std::string& git_hash, std::uint64_t rows, int frames, std::vector<std::string>& notes);

  // rows[from..] appended to the series (each row as long as the columns; a column is made
  // on its first rows)
  void append_rows(const std::vector<std::string>& columns, const std::vector<std::vector<double>>& rows,
                   std::size_t from);
  std::uint64_t rows() const { return rows_; }
  // the next frame group, /frames/NNNNNN
  void write_frame(const snapshot::Snapshot& s);
  int frames() const { return frames_; }
  // flush to disk, and rewrite run.xdmf for the frames so far
  void flush();
  // flush to disk only (after each frame: cheap, no run.xdmf and no fsync)
  void flush_data();
  void close();

 private:
  void write_xdmf();
  H5File f_;
  std::uint64_t rows_ = 0;
  int frames_ = 0;
};

// Frame group names of a run file, in order ("000000", ...).
std::vector<std::string> frame_names(const H5File& f);
// A saved snapshot back from /frames/<name> (what `runout render` and `runout analyze` read).
snapshot::Snapshot read_frame(const H5File& f, const std::string& name);
// Whether /frames/<name> is whole, from its metadata alone (attributes, datasets and their
// sizes; no data read): Error(io) naming the file, the frame and what is missing or wrong.
void check_frame(const H5File& f, const std::string& name);

}  // namespace runout::io
