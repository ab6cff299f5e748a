// HDF5 results: series, snapshots, arrays and attributes read back exactly; the file appears at
// its final path only on close(); flush() leaves a readable checkpoint; errors name file and
// dataset.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <thread>

#include "core/error.hpp"
#include "core/version.hpp"
#include "io/hdf5.hpp"
#include "support_io.hpp"

namespace fs = std::filesystem;
using auger::InputError;
using auger::RunError;
using namespace auger::io;
using auger::io::testing::file_names;
using auger::io::testing::message_of;

namespace {
class Hdf5 : public auger::io::testing::ScratchDir {};

const std::string kConfig = "[run]\nseed = 7\n[output]\nhdf5 = true  # \"quoted\" and ünïcode\n";

PointCloud sample_cloud(std::size_t n, double shift) {
  PointCloud c;
  Field radius{"radius_m", 1, {}}, velocity{"velocity_m_s", 3, {}}, clump{"clump_id", 1, {}};
  for (std::size_t i = 0; i < n; ++i) {
    c.xyz.insert(c.xyz.end(), {0.001 * i + shift, -0.5 * i, 1e-3 / (i + 1.0)});
    radius.values.push_back(0.004 + 1e-6 * i);
    velocity.values.insert(velocity.values.end(), {1.0 * i, -2.0 * i, shift});
    clump.values.push_back(static_cast<double>(i / 4));
  }
  c.fields = {radius, velocity, clump};
  return c;
}
}  // namespace

TEST_F(Hdf5, SeriesRoundTripAcrossChunkBuffers) {
  const fs::path p = dir / "results.h5";
  const std::size_t rows = 2500;  // more than two 1024-row buffers, and a partial one
  {
    H5Results h5(p, kConfig, 7);
    h5.define_series("series", {"t_s", "torque_nm", "fz_n"});
    h5.define_series("drill/energy", {"t_s", "kinetic_j"});
    for (std::size_t i = 0; i < rows; ++i) {
      const double t = 1e-4 * static_cast<double>(i);
      h5.append_row("series", {t, std::sin(t) * 30.0, -1.0 / (1.0 + t)});
      if (i % 10 == 0) h5.append_row("drill/energy", {t, 0.5 * t * t});
    }
    h5.close();
  }
  const auto t = read_series_column(p, "series", "t_s");
  const auto m = read_series_column(p, "series", "torque_nm");
  const auto f = read_series_column(p, "series", "fz_n");
  ASSERT_EQ(t.size(), rows);
  ASSERT_EQ(m.size(), rows);
  for (std::size_t i = 0; i < rows; ++i) {
    const double ti = 1e-4 * static_cast<double>(i);
    ASSERT_EQ(t[i], ti);
    ASSERT_EQ(m[i], std::sin(ti) * 30.0);
    ASSERT_EQ(f[i], -1.0 / (1.0 + ti));
  }
  EXPECT_EQ(read_series_column(p, "drill/energy", "kinetic_j").size(), 250u);
  EXPECT_EQ(read_series_columns(p, "series"),
            (std::vector<std::string>{"t_s", "torque_nm", "fz_n"}));
  EXPECT_EQ(file_names(dir), std::vector<std::string>{"results.h5"});  // the .part is gone
}

TEST_F(Hdf5, ConfigVersionSeedAndAttributes) {
  const fs::path p = dir / "r.h5";
  const std::uint64_t seed = (std::uint64_t{1} << 63) + 12345;  // not representable as a double
  std::string big_config(200000, 'x');                          // beyond the 64 KiB compact limit
  big_config += "\nend";
  {
    H5Results h5(p, big_config, seed);
    h5.set_attribute("scenario", std::string("drill"));
    h5.set_attribute("dt_s", 2.5e-6);
    h5.set_attribute("dt_s", 5e-6);  // replaced
    h5.set_attribute("empty", std::string());
    h5.close();
  }
  EXPECT_EQ(read_string_attribute(p, "config_toml"), big_config);
  EXPECT_EQ(read_string_attribute(p, "version"), std::string(auger::version()));
  EXPECT_EQ(read_seed(p), seed);
  EXPECT_EQ(read_string_attribute(p, "scenario"), "drill");
  EXPECT_EQ(read_string_attribute(p, "empty"), "");
  EXPECT_EQ(read_double_attribute(p, "dt_s"), 5e-6);

  const fs::path q = dir / "small.h5";
  H5Results small(q, kConfig, 7);
  small.close();
  EXPECT_EQ(read_string_attribute(q, "config_toml"), kConfig);
  EXPECT_EQ(read_seed(q), 7u);
  EXPECT_EQ(read_double_attribute(q, "seed"), 7.0);
}

TEST_F(Hdf5, SnapshotsRoundTripInFieldOrder) {
  const fs::path p = dir / "r.h5";
  {
    H5Results h5(p, kConfig, 1);
    h5.write_snapshot(0, 0.0, sample_cloud(10, 0.0));
    h5.write_snapshot(10, 0.02, sample_cloud(5, 1.0));
    h5.write_snapshot(2, 0.04, sample_cloud(1000, 2.0));
    h5.write_snapshot(10, 0.2, sample_cloud(7, 3.0));  // replaces snapshot 10
    h5.write_snapshot(3, 0.06, PointCloud{});          // an empty bin is still a snapshot
    h5.close();
  }
  EXPECT_EQ(read_snapshot_indices(p), (std::vector<int>{0, 2, 3, 10}));
  const Snapshot s = read_snapshot(p, 10);
  const PointCloud expected = sample_cloud(7, 3.0);
  EXPECT_EQ(s.index, 10);
  EXPECT_EQ(s.time_s, 0.2);
  EXPECT_EQ(s.points.xyz, expected.xyz);
  ASSERT_EQ(s.points.fields.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(s.points.fields[k].name, expected.fields[k].name);
    EXPECT_EQ(s.points.fields[k].components, expected.fields[k].components);
    EXPECT_EQ(s.points.fields[k].values, expected.fields[k].values);
  }
  EXPECT_EQ(read_snapshot(p, 2).points.xyz, sample_cloud(1000, 2.0).xyz);  // compressed chunks
  EXPECT_TRUE(read_snapshot(p, 3).points.xyz.empty());
  EXPECT_EQ(read_array(p, "snapshots/0/radius_m"), sample_cloud(10, 0.0).fields[0].values);
  EXPECT_NE(message_of<InputError>([&] { read_snapshot(p, 4); }).find("no snapshot 'snapshots/4'"),
            std::string::npos);
}

TEST_F(Hdf5, ArraysOverwriteAndNest) {
  const fs::path p = dir / "r.h5";
  const std::vector<double> forces{1, 2, 3, 4, 5, 6};
  {
    H5Results h5(p, kConfig, 1);
    h5.write_array("wear_m", {1.0, 2.0});
    h5.write_array("wear_m", {3.0, 4.0, 5.0});  // replaced, new size
    h5.write_array("loads/force_n", forces, 3);
    h5.write_array("loads/empty", {});
    h5.close();
  }
  EXPECT_EQ(read_array(p, "wear_m"), (std::vector<double>{3.0, 4.0, 5.0}));
  EXPECT_EQ(read_array(p, "loads/force_n"), forces);
  EXPECT_TRUE(read_array(p, "loads/empty").empty());
}

TEST_F(Hdf5, NoFileAtFinalPathWithoutClose) {
  const fs::path p = dir / "results.h5";
  {
    H5Results h5(p, kConfig, 1);
    h5.define_series("series", {"t_s"});
    h5.append_row("series", {0.5});
    EXPECT_FALSE(fs::exists(p));
    // the run fails here: no close()
  }
  EXPECT_FALSE(fs::exists(p));
  // What it wrote stays readable under the .part name for diagnosis.
  EXPECT_EQ(file_names(dir), std::vector<std::string>{"results.h5.part"});
  EXPECT_EQ(read_series_column(dir / "results.h5.part", "series", "t_s"), std::vector<double>{0.5});

  // An exception thrown mid-run behaves the same.
  const fs::path q = dir / "thrown.h5";
  EXPECT_THROW(
      {
        H5Results h5(q, kConfig, 1);
        h5.append_row("undefined", {1.0});
        h5.close();
      },
      RunError);
  EXPECT_FALSE(fs::exists(q));
}

TEST_F(Hdf5, FlushLeavesAReadableCheckpoint) {
  const fs::path p = dir / "results.h5";
  H5Results h5(p, kConfig, 3);
  h5.define_series("series", {"t_s", "f_n"});
  for (int i = 0; i < 10; ++i) h5.append_row("series", {0.1 * i, 2.0 * i});
  h5.flush();
  // A copy taken now is what a killed run would leave: the 10 buffered rows are in it.
  fs::copy_file(dir / "results.h5.part", dir / "checkpoint.h5");
  for (int i = 10; i < 20; ++i) h5.append_row("series", {0.1 * i, 2.0 * i});
  EXPECT_EQ(read_series_column(dir / "checkpoint.h5", "series", "f_n").size(), 10u);
  EXPECT_EQ(read_series_column(dir / "checkpoint.h5", "series", "f_n")[9], 18.0);
  h5.close();
  EXPECT_EQ(read_series_column(p, "series", "f_n").size(), 20u);
  EXPECT_EQ(h5.path(), p);
}

TEST_F(Hdf5, CloseReplacesAnOlderResult) {
  const fs::path p = dir / "results.h5";
  for (int run = 1; run <= 2; ++run) {
    H5Results h5(p, kConfig, static_cast<std::uint64_t>(run));
    h5.close();
    h5.close();  // a second close does nothing
  }
  EXPECT_EQ(read_seed(p), 2u);
}

TEST_F(Hdf5, MisuseIsARunError) {
  H5Results h5(dir / "r.h5", kConfig, 1);
  h5.define_series("series", {"t_s", "f_n"});
  EXPECT_NE(message_of<RunError>([&] {
              h5.append_row("series", {1.0});
            }).find("row has 1 values, expected 2 (t_s, f_n)"),
            std::string::npos);
  EXPECT_NE(message_of<RunError>([&] {
              h5.append_row("other", {1.0});
            }).find("series 'other' was not defined"),
            std::string::npos);
  EXPECT_THROW(h5.define_series("series", {"t_s"}), RunError);
  EXPECT_THROW(h5.define_series("bad", {"a", "a"}), RunError);
  EXPECT_THROW(h5.define_series("bad2", {}), RunError);
  EXPECT_THROW(h5.define_series("a//b", {"x"}), RunError);
  EXPECT_THROW(h5.write_array("odd", {1, 2, 3, 4}, 3), RunError);
  EXPECT_THROW(h5.write_array("series", {1.0}), RunError);
  PointCloud bad = sample_cloud(3, 0.0);
  bad.fields[1].values.pop_back();
  EXPECT_NE(message_of<RunError>([&] {
              h5.write_snapshot(0, 0.0, bad);
            }).find("'velocity_m_s' has 8 values"),
            std::string::npos);
  EXPECT_THROW(h5.write_snapshot(-1, 0.0, PointCloud{}), RunError);
  h5.close();
  EXPECT_NE(message_of<RunError>([&] {
              h5.append_row("series", {1.0, 2.0});
            }).find("already closed"),
            std::string::npos);
  EXPECT_THROW(h5.set_attribute("x", 1.0), RunError);
}

TEST_F(Hdf5, ReadErrorsNameTheFileAndDataset) {
  const fs::path p = dir / "r.h5";
  {
    H5Results h5(p, kConfig, 1);
    h5.define_series("series", {"t_s", "torque_nm"});
    h5.append_row("series", {0.0, 1.0});
    h5.close();
  }
  EXPECT_EQ(message_of<InputError>([&] { read_series_column(p, "series", "power_w"); }),
            p.string() + ": no series column 'series/power_w' (columns: t_s,torque_nm)");
  EXPECT_EQ(message_of<InputError>([&] { read_series_column(p, "nothing", "t_s"); }),
            p.string() + ": no series column 'nothing/t_s'");
  EXPECT_EQ(message_of<InputError>([&] { read_array(p, "wear_m"); }),
            p.string() + ": no dataset 'wear_m'");
  EXPECT_EQ(message_of<InputError>([&] { read_array(p, "series"); }),
            p.string() + ": 'series' is not a dataset");
  EXPECT_EQ(message_of<InputError>([&] { read_string_attribute(p, "nope"); }),
            p.string() + ": no attribute 'nope'");
  EXPECT_NE(
      message_of<InputError>([&] { read_string_attribute(p, "seed"); }).find("is not a string"),
      std::string::npos);
  EXPECT_NE(
      message_of<InputError>([&] { read_double_attribute(p, "version"); }).find("is not numeric"),
      std::string::npos);

  const fs::path text = dir / "not.h5";
  std::ofstream(text) << "not hdf5\n";
  EXPECT_EQ(message_of<InputError>([&] { read_array(text, "x"); }),
            text.string() + ": not an HDF5 file: expected an HDF5 results file");
  const fs::path missing = dir / "missing.h5";
  EXPECT_NE(message_of<InputError>([&] {
              read_seed(missing);
            }).find(missing.string() + ": cannot read the file"),
            std::string::npos);
}

TEST_F(Hdf5, ParallelEvaluationsWriteTheirOwnFiles) {
  // Batch studies run one DEM evaluation per thread, each with its own results file.
  constexpr int kThreads = 4, kRows = 3000;
  std::vector<std::thread> workers;
  for (int w = 0; w < kThreads; ++w) {
    workers.emplace_back([&, w] {
      H5Results h5(dir / ("eval_" + std::to_string(w) + ".h5"), kConfig,
                   static_cast<std::uint64_t>(w));
      h5.define_series("series", {"t_s", "value"});
      for (int i = 0; i < kRows; ++i) h5.append_row("series", {1.0 * i, 1000.0 * w + i});
      h5.write_snapshot(0, 0.0, sample_cloud(50, w));
      h5.close();
    });
  }
  for (auto& t : workers) t.join();
  for (int w = 0; w < kThreads; ++w) {
    const fs::path p = dir / ("eval_" + std::to_string(w) + ".h5");
    const auto v = read_series_column(p, "series", "value");
    ASSERT_EQ(v.size(), static_cast<std::size_t>(kRows));
    EXPECT_EQ(v.back(), 1000.0 * w + kRows - 1);
    EXPECT_EQ(read_seed(p), static_cast<std::uint64_t>(w));
    EXPECT_EQ(read_snapshot(p, 0).points.xyz, sample_cloud(50, w).xyz);
  }
}
