// SPDX-License-Identifier: MIT
#include "core/initial_conditions.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/error.hpp"

namespace gb::core {
namespace {

using testing::HasSubstr;
using testing::ThrowsMessage;

std::filesystem::path temp_file(const std::string& name, const std::string& text) {
  const auto p =
      std::filesystem::temp_directory_path() / ("gb_ic_" + std::to_string(::getpid()) + "_" + name);
  std::ofstream(p) << text;
  return p;
}

TEST(InitialCsv, RoundTripsInCmAndReduced) {
  InitialConditions ic;
  ic.push_back(0, 10.0, 20.0, 1.6e-4, -2e-5, 1e-6, 1.0);
  ic.push_back(7, 12.5, 20.0, -1.6e-4, 0.0, 0.0, 1.0);
  Units u;
  for (bool physical : {true, false}) {
    const auto p = temp_file(physical ? "cm.csv" : "red.csv", "");
    write_initial_csv(p, ic, u, physical);
    const auto back = read_initial_csv(p, u);
    ASSERT_EQ(back.size(), 2u);
    EXPECT_EQ(back.id[1], 7);
    EXPECT_NEAR(back.x[1], 12.5, 1e-12);
    EXPECT_NEAR(back.vx[0], 1.6e-4, 1e-18);
    EXPECT_NEAR(back.omega[0], 1e-6, 1e-20);
    EXPECT_NEAR(back.radius[0], 1.0, 1e-15);
    std::filesystem::remove(p);
  }
}

TEST(InitialCsv, ReadsCmWithTheCaseUnits) {
  const auto p = temp_file("cm2.csv",
                           "# units: length=cm velocity=cm/s angular_velocity=rad/s\n"
                           "id,x,y,vx,vy,omega,radius\n0,8.0,1.6,52.0,0,0,0.8\n");
  const auto ic = read_initial_csv(p, Units{});
  EXPECT_DOUBLE_EQ(ic.x[0], 10.0);
  EXPECT_DOUBLE_EQ(ic.vx[0], 52.0 / 3e5);
  EXPECT_DOUBLE_EQ(ic.radius[0], 1.0);
  std::filesystem::remove(p);
}

TEST(InitialCsv, BadInputNamesFileAndLine) {
  const std::string units = "# units: length=sigma velocity=sigma/tau angular_velocity=rad/tau\n";
  const std::string header = "id,x,y,vx,vy,omega,radius\n";
  const std::pair<std::string, std::string> bad[] = {
      {header + "0,1,1,0,0,0,1\n", ":1: missing '# units:"},
      {units + "id,x,y\n", ":2: expected the header 'id,x,y,vx,vy,omega,radius'"},
      {units + header + "0,1,1,0,0,0\n", ":3: expected 7 fields, got 6"},
      {units + header + "0,1,abc,0,0,0,1\n", ":3: column 'y' = 'abc': expected a finite number"},
      {units + header + "0,1,1,0,0,0,-1\n", ":3: radius = -1: must be > 0"},
      {units + header, "no disks after the header"},
      {"# units: length=mm velocity=cm/s angular_velocity=rad/s\n" + header,
       "length=mm: expected 'sigma' or 'cm'"},
  };
  int k = 0;
  for (const auto& [text, message] : bad) {
    const auto p = temp_file("bad" + std::to_string(k++) + ".csv", text);
    EXPECT_THAT([&] { read_initial_csv(p, Units{}); },
                ThrowsMessage<InputError>(testing::AllOf(HasSubstr(p.string()), HasSubstr(message))))
        << message;
    std::filesystem::remove(p);
  }
  EXPECT_THAT([] { read_initial_csv("/nonexistent/ic.csv", Units{}); },
              ThrowsMessage<IoError>(HasSubstr("/nonexistent/ic.csv: cannot open")));
}

}  // namespace
}  // namespace gb::core
