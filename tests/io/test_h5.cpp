// HDF5 layer: archives and run files round trip; damaged files are I/O errors, not crashes.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/archive.hpp"
#include "core/error.hpp"
#include "io/h5.hpp"
#include "io/run_file.hpp"
#include "snapshot/snapshot.hpp"

using namespace runout;
namespace fs = std::filesystem;

namespace {
std::string temp_dir(const std::string& name) {
  const auto d = fs::temp_directory_path() / ("runout_io_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d.string();
}
}  // namespace

TEST(Archive, RoundTripThroughHdf5KeepsEveryTypeAndValue) {
  const std::string d = temp_dir("archive");
  Archive a;
  const std::vector<double> big = {1.5, -2.25, 1e-300, std::nan("")};
  a.put("fluid/f", big);
  a.put_view("fluid/view", big.data(), 3);
  a.put("grains/r", std::vector<float>{0.5f, 0.75f});
  a.put("contacts/pi", std::vector<std::int32_t>{3, -1, 7});
  a.put_int("run/steps", 123456789012345);
  a.put("run/t0", 0.125);
  a.put_text("run/name", "tiny");
  a.put("empty", std::vector<double>{});
  io::write_archive(d + "/c.h5", a, {{"config", "x = 1"}});
  EXPECT_FALSE(fs::exists(d + "/c.h5.tmp"));
  const Archive b = io::read_archive(d + "/c.h5");
  const auto f = b.get<double>("fluid/f", 4);
  EXPECT_EQ(f[0], 1.5);
  EXPECT_EQ(f[2], 1e-300);
  EXPECT_TRUE(std::isnan(f[3]));
  EXPECT_EQ(b.get<double>("fluid/view"), std::vector<double>({1.5, -2.25, 1e-300}));
  EXPECT_EQ(b.get<float>("grains/r")[1], 0.75f);
  EXPECT_EQ(b.get<std::int32_t>("contacts/pi"), std::vector<std::int32_t>({3, -1, 7}));
  EXPECT_EQ(b.get_int("run/steps"), 123456789012345);
  EXPECT_EQ(b.get_double("run/t0"), 0.125);
  EXPECT_EQ(b.get_text("run/name"), "tiny");
  EXPECT_TRUE(b.get<double>("empty").empty());
  // wrong type, wrong length, missing: I/O errors naming the entry
  try {
    b.get<float>("fluid/f");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), Exit::io);
    EXPECT_NE(std::string(e.what()).find("fluid/f"), std::string::npos);
  }
  EXPECT_THROW(b.get<double>("fluid/f", 5), Error);
  EXPECT_THROW(b.get<double>("nothing"), Error);
}

TEST(Archive, DamagedOrMissingFilesAreIoErrors) {
  const std::string d = temp_dir("damaged");
  Archive a;
  a.put("x", std::vector<double>(10000, 1.0));
  io::write_archive(d + "/c.h5", a);
  // truncated, as a kill in the middle of a plain write would leave it
  fs::resize_file(d + "/c.h5", 3000);
  for (const std::string& p : {d + "/c.h5", d + "/missing.h5"}) {
    try {
      io::read_archive(p);
      FAIL() << p;
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), Exit::io);
      EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
    }
  }
  std::ofstream(d + "/text.h5") << "not hdf5";
  EXPECT_THROW(io::read_archive(d + "/text.h5"), Error);
  // an unwritable place
  EXPECT_THROW(io::write_archive(d + "/no/such/dir/c.h5", a), Error);
}

TEST(RunFile, FramesAndSeriesRoundTripAndResumeDropsWhatCameAfter) {
  const std::string d = temp_dir("run");
  const std::vector<std::string> cols = {"t", "t_over_tau_c", "runout"};
  snapshot::SyntheticSpec spec;
  spec.grains = 300;
  spec.nx = 64;
  spec.ny = 16;
  const snapshot::Snapshot s = snapshot::synthetic(spec);
  {
    io::RunFile f = io::RunFile::create(d + "/run.h5", "a = 1\n", "0.1.0", "abc");
    std::vector<std::vector<double>> rows = {{0, 0, 1}, {1, 0.5, 1.1}, {2, 1, 1.2}};
    f.append_rows(cols, rows, 0);
    f.write_frame(s);
    f.write_frame(s);
    f.write_frame(s);
    f.close();
  }
  EXPECT_TRUE(fs::exists(d + "/run.xdmf"));
  {
    io::H5File f = io::H5File::open(d + "/run.h5", false);
    EXPECT_EQ(f.read_text("/config"), "a = 1\n");
    EXPECT_EQ(f.attr_text("/config", "git_hash"), "abc");
    EXPECT_EQ(f.read_doubles("/series/runout"), std::vector<double>({1, 1.1, 1.2}));
    EXPECT_EQ(f.attr_text("/series/t", "units"), "s");
    ASSERT_EQ(io::frame_names(f).size(), 3u);
    const snapshot::Snapshot r = io::read_frame(f, "000001");
    EXPECT_EQ(r.grains.x, s.grains.x);
    EXPECT_EQ(r.grains.layer, s.grains.layer);
    EXPECT_EQ(r.field.nx, s.field.nx);
    EXPECT_EQ(r.t_tau, s.t_tau);
    EXPECT_EQ(r.title, s.title);
    for (std::size_t k = 0; k < s.field.nodes(); ++k) {
      if (std::isnan(s.field.pressure[k])) EXPECT_TRUE(std::isnan(r.field.pressure[k]));
      else EXPECT_EQ(r.field.pressure[k], s.field.pressure[k]);
      EXPECT_NEAR(r.field.speed[k], std::hypot(s.field.ux[k], s.field.uy[k]), 1e-6f);
    }
  }
  // a resume from a checkpoint that had 2 rows and 1 frame
  std::vector<std::string> notes;
  {
    io::RunFile f = io::RunFile::resume(d + "/run.h5", "a = 1\n", "0.1.0", "abc", 2, 1, notes);
    EXPECT_TRUE(notes.empty());
    EXPECT_EQ(f.rows(), 2u);
    EXPECT_EQ(f.frames(), 1);
    f.append_rows(cols, {{0, 0, 1}, {1, 0.5, 1.1}, {2, 1, 7}}, 2);
    f.write_frame(s);
    f.close();
  }
  io::H5File f = io::H5File::open(d + "/run.h5", false);
  EXPECT_EQ(f.read_doubles("/series/runout"), std::vector<double>({1, 1.1, 7}));
  EXPECT_EQ(io::frame_names(f), std::vector<std::string>({"000000", "000001"}));
}

TEST(RunFile, ADamagedRunFileIsMovedAsideOnResume) {
  const std::string d = temp_dir("damagedrun");
  std::ofstream(d + "/run.h5") << "garbage";
  std::vector<std::string> notes;
  io::RunFile f = io::RunFile::resume(d + "/run.h5", "", "0.1.0", "abc", 5, 2, notes);
  EXPECT_EQ(notes.size(), 1u);
  EXPECT_TRUE(fs::exists(d + "/run.h5.damaged"));
  EXPECT_EQ(f.rows(), 0u);
  f.close();
}
