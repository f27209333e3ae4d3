// The runs' figures show what differs: the path figure magnifies the
// tracking error about the desired path by a round k, written in its title
// and legend, chosen from the error after the transient; each error plot has
// a second panel from the transient's end on, scaled to that part.
#include "io/figures.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace fassmc {
namespace {

// A figure data file (RunFileOptions::figure_data) of a circle of radius
// 0.05 m, its error `transient` [m] before t = 1 s and `error` [m] after.
std::string WriteData(const std::string& name, double transient, double error) {
  const std::string path = (std::filesystem::temp_directory_path() / name).string();
  std::ofstream out(path);
  for (int k = 0; k <= 2000; ++k) {
    const double t = 1e-3 * k, xd = 0.05 * std::cos(M_PI * t), yd = 0.05 * std::sin(M_PI * t);
    const double e = t < 1.0 ? transient : error;
    out << t << ' ' << xd + e << ' ' << yd << ' ' << xd << ' ' << yd << ' ' << 1e3 * e << " 0 0.1 0 0 0 \n";
  }
  return path;
}

bool Has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(FiguresTest, MagnificationIsTheLargestRoundNumberThatKeepsTheErrorATenthOfThePath) {
  for (double error : {1.3e-5, 3e-5, 7e-5, 2.3e-4, 1.1e-3}) {
    const double k = Magnification(error, 0.1);
    EXPECT_LE(k * error, 0.1 * 0.1 * (1 + 1e-12)) << error;
    const double m = k / std::pow(10.0, std::floor(std::log10(k) + 1e-12));
    EXPECT_TRUE(std::abs(m - 1) < 1e-9 || std::abs(m - 2) < 1e-9 || std::abs(m - 5) < 1e-9) << k;
    // The next round number would make the error larger than a tenth.
    const double next = std::abs(m - 2) < 1e-9 ? 2.5 * k : 2 * k;
    EXPECT_GT(next * error, 0.1 * 0.1) << error;
  }
  EXPECT_EQ(Magnification(1.9e-4, 0.1), 50.0);
  EXPECT_EQ(Magnification(0.05, 0.1), 1.0) << "an error already visible is not shrunk";
  EXPECT_EQ(Magnification(0.0, 0.1), 1.0);
}

TEST(FiguresTest, ThePathFigureCarriesTheMagnificationChosenAfterTheTransient) {
  // 14 mm at the start, 0.19 mm after it: k from the 0.19 mm (0.1 m path: k = 50).
  const std::vector<FigureRun> runs{{"fassmc", WriteData("fassmc_fig_a.dat", 0.014, 1.9e-4)},
                                    {"smc", WriteData("fassmc_fig_b.dat", 0.014, 1e-4)}};
  const FigureScale scale = ScaleFigures(runs, 1.0);
  EXPECT_NEAR(scale.path_size, 0.1, 1e-6);
  EXPECT_NEAR(scale.max_error, 1.9e-4, 1e-9);
  EXPECT_EQ(scale.magnification, 50.0);
  const std::vector<FigureSpec> figs = RunFigures(runs, scale, 3, 2, "/out");
  ASSERT_FALSE(figs.empty());
  const std::string& xy = figs.front().body;
  EXPECT_EQ(figs.front().base, "/out/xy");
  EXPECT_TRUE(Has(xy, "magnified 50 times")) << xy;
  EXPECT_TRUE(Has(xy, "$4 + 50*($2 - $4)")) << "x_d + k (x - x_d): " << xy;
  EXPECT_TRUE(Has(xy, "$5 + 50*($3 - $5)")) << "y_d + k (y - y_d): " << xy;
  EXPECT_TRUE(Has(xy, "title 'fassmc (error x 50)'")) << xy;
  EXPECT_TRUE(Has(xy, "title 'smc (error x 50)'")) << xy;
  EXPECT_TRUE(Has(xy, "using 4:5")) << "the desired path: " << xy;
  for (const auto& p : runs) std::remove(p.data.c_str());
}

TEST(FiguresTest, AnErrorAlreadyVisibleIsDrawnAsItIs) {
  const std::vector<FigureRun> runs{{"pd", WriteData("fassmc_fig_c.dat", 0.02, 0.02)}};
  const FigureScale scale = ScaleFigures(runs, 1.0);
  EXPECT_EQ(scale.magnification, 1.0);
  const std::string xy = RunFigures(runs, scale, 2, 2, "/out").front().body;
  EXPECT_FALSE(Has(xy, "magnified")) << xy;
  EXPECT_TRUE(Has(xy, "using 2:3")) << xy;
  std::remove(runs[0].data.c_str());
}

TEST(FiguresTest, EveryErrorPlotHasAPanelAfterTheTransient) {
  const std::vector<FigureRun> runs{{"fassmc", "/data/fassmc.dat"}};
  FigureScale scale;
  scale.after = 0.5;  // a scenario's own transient time
  const std::vector<FigureSpec> figs = RunFigures(runs, scale, 3, 3, "/out");
  std::vector<std::string> errors;
  for (const FigureSpec& f : figs) {
    const std::string name = std::filesystem::path(f.base).filename().string();
    if (name.size() < 6 || name.compare(name.size() - 6, 6, "_error") != 0) continue;
    errors.push_back(name);
    EXPECT_TRUE(Has(f.body, "set multiplot layout 2,1")) << name;
    EXPECT_TRUE(Has(f.body, "after the transient (t >= 0.5 s)")) << name;
    EXPECT_TRUE(Has(f.body, "set xrange [0.5:*]")) << name;
    EXPECT_TRUE(Has(f.body, "($1 >= 0.5 ? $")) << "only that part sets the scale: " << name;
  }
  EXPECT_EQ(errors, (std::vector<std::string>{"joint1_error", "joint2_error", "joint3_error", "x_error", "y_error",
                                              "z_error"}));
}

TEST(FiguresTest, TheTorqueFigureHasAPanelPerJointAndLog) {
  const FigureSpec f = TorqueFigure({{"fit", "/a.fit.csv"}, {"prediction", "/a.validation.csv"}}, 3, "/a.torques");
  EXPECT_TRUE(Has(f.body, "set multiplot layout 3,2")) << f.body;
  EXPECT_TRUE(Has(f.body, "'prediction, joint 3'")) << f.body;
  EXPECT_EQ(f.width, 1400);
  EXPECT_EQ(f.height, 900);
}

}  // namespace
}  // namespace fassmc
