// hfdraco_bench -scaling (issue 12): rows, CSV and the log-log SVG on tiny generated surfaces,
// and its refusal of bad sizes.
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "util/test_env.h"

namespace {

using hftest::RunCommand;
using hftest::ToolPath;

std::vector<std::string> SplitLines(const std::string &text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::vector<std::string> Split(const std::string &text, char sep) {
  std::vector<std::string> items;
  size_t start = 0;
  while (start <= text.size()) {
    const size_t end = std::min(text.find(sep, start), text.size());
    items.push_back(text.substr(start, end - start));
    start = end + 1;
  }
  return items;
}

// A table row: codec, then the 13 columns after the params (which may hold a space).
struct TableRow {
  std::string codec;
  std::vector<std::string> columns;  // points bytes bpp pts_out enc_s enc_cpu_s dec_s enc_MiB
                                     // enc_B/pt dec_MiB dec_B/pt enc_us/pt ratio
  double Number(int i) const { return std::atof(columns[i].c_str()); }
};

std::vector<TableRow> TableRows(const std::string &output) {
  std::vector<TableRow> rows;
  for (const std::string &line : SplitLines(output)) {
    std::istringstream in(line);
    std::vector<std::string> tokens;
    for (std::string t; in >> t;) tokens.push_back(t);
    if (tokens.size() < 15 || (tokens[0] != "heightfield" && tokens[0] != "kd_tree")) continue;
    TableRow row;
    row.codec = tokens[0];
    row.columns.assign(tokens.end() - 13, tokens.end());
    rows.push_back(row);
  }
  return rows;
}

// Well-formed XML, enough for our SVG: balanced tags with one root, quoted attribute values,
// only the five predefined entities. Returns "" or what is wrong.
std::string XmlProblem(const std::string &xml) {
  std::vector<std::string> open;
  int roots = 0;
  auto check_text = [](const std::string &text) -> std::string {
    for (size_t i = text.find('&'); i != std::string::npos; i = text.find('&', i + 1)) {
      const size_t semi = text.find(';', i);
      const std::string entity = semi == std::string::npos ? "" : text.substr(i, semi - i + 1);
      if (entity != "&amp;" && entity != "&lt;" && entity != "&gt;" && entity != "&quot;" &&
          entity != "&apos;")
        return "bad entity at '" + text.substr(i, 12) + "'";
    }
    return "";
  };
  size_t pos = 0;
  while (pos < xml.size()) {
    const size_t lt = xml.find('<', pos);
    const std::string text =
        xml.substr(pos, lt == std::string::npos ? std::string::npos : lt - pos);
    if (!check_text(text).empty()) return check_text(text);
    if (text.find('>') != std::string::npos) return "stray '>' in text";
    if (lt == std::string::npos) {
      if (text.find_first_not_of(" \n\r\t") != std::string::npos && open.empty())
        return "text after the root";
      break;
    }
    // The tag's end: the first '>' outside quotes.
    size_t i = lt + 1;
    char quote = 0;
    for (; i < xml.size(); ++i) {
      if (quote) {
        if (xml[i] == quote) quote = 0;
        else if (xml[i] == '<') return "'<' in an attribute value";
      } else if (xml[i] == '"' || xml[i] == '\'') {
        quote = xml[i];
      } else if (xml[i] == '>') {
        break;
      }
    }
    if (i >= xml.size()) return "unterminated tag";
    std::string tag = xml.substr(lt + 1, i - lt - 1);
    pos = i + 1;
    if (!tag.empty() && (tag[0] == '?' || tag[0] == '!')) continue;  // declaration, comment
    if (!check_text(tag).empty()) return check_text(tag);
    if (!tag.empty() && tag[0] == '/') {
      const std::string name = tag.substr(1);
      if (open.empty() || open.back() != name) return "unbalanced </" + name + ">";
      open.pop_back();
      continue;
    }
    const bool self_closing = !tag.empty() && tag.back() == '/';
    const std::string name = tag.substr(0, tag.find_first_of(" \n\t/"));
    if (name.empty()) return "tag without a name";
    if (open.empty()) {
      if (++roots > 1) return "more than one root element";
    }
    if (!self_closing) open.push_back(name);
  }
  if (!open.empty()) return "unclosed <" + open.back() + ">";
  if (roots != 1) return "no root element";
  return "";
}

class BenchScaling : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = hftest::TempDir(std::string("bench_scaling_") +
                           ::testing::UnitTest::GetInstance()->current_test_info()->name());
    bench_ = ToolPath("hfdraco_bench");
  }
  std::string dir_, bench_;
};

TEST_F(BenchScaling, RowsCsvAndLogLogSvg) {
  const std::string csv = dir_ + "/s.csv", svg = dir_ + "/s.svg";
  // Sizes out of order: they run smallest first.
  const auto run = RunCommand(bench_ + " -scaling 0.004,0.002 -threads 1 -csv " + csv +
                              " -svg " + svg);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("enc_us/pt"), std::string::npos) << run.output;
  const std::vector<TableRow> rows = TableRows(run.output);
  ASSERT_EQ(rows.size(), 4u) << run.output;
  const char *codecs[] = {"heightfield", "kd_tree", "heightfield", "kd_tree"};
  const double points[] = {2000, 2000, 4000, 4000};
  for (size_t r = 0; r < rows.size(); ++r) {
    const TableRow &row = rows[r];
    SCOPED_TRACE(run.output);
    EXPECT_EQ(row.codec, codecs[r]);
    EXPECT_EQ(row.Number(0), points[r]);
    EXPECT_GT(row.Number(1), 0);
    // bits per point agrees with bytes and points.
    EXPECT_NEAR(row.Number(2), 8 * row.Number(1) / points[r], 1e-3);
    if (row.codec == "heightfield") {
      EXPECT_LE(row.Number(2), 2.0 + 1e-9);  // the default rate, met
      EXPECT_GT(row.Number(2), 1.5);
    } else {
      EXPECT_EQ(row.Number(3), points[r]);  // kd-tree decodes every point
      EXPECT_GT(row.Number(2), 10);
    }
    EXPECT_GT(row.Number(3), 0);
    EXPECT_GT(row.Number(4), 0);  // encode seconds
    // Single-threaded: the encode's CPU time is about its wall time, never much more.
    if (row.codec == "heightfield") {
      EXPECT_GT(row.Number(5), 0);
      EXPECT_LT(row.Number(5), 1.2 * row.Number(4) + 0.01);
    }
    // Peak memory measured: MiB > 0, and bytes per point = MiB * 2^20 / points.
    for (int c : {7, 9}) {
      EXPECT_GT(row.Number(c), 0) << row.columns[c];
      EXPECT_NEAR(row.Number(c + 1), row.Number(c) * 1048576.0 / points[r],
                  0.06 * 1048576.0 / points[r] + 0.1);
    }
    // (enc_s is printed in whole milliseconds.)
    EXPECT_NEAR(row.Number(11), 1e6 * row.Number(4) / points[r],
                1e6 * 0.0005 / points[r] + 0.01 * row.Number(11) + 0.002);
    if (r < 2) {
      EXPECT_EQ(row.columns[12], "1.00");  // ratio to itself at the smallest size
    }
    EXPECT_GT(row.Number(12), 0);
  }

  const std::vector<std::string> lines = SplitLines(hftest::ReadFileBytes(csv));
  ASSERT_EQ(lines.size(), 5u);
  const std::vector<std::string> header = Split(lines[0], ',');
  ASSERT_EQ(header.size(), 16u) << lines[0];
  EXPECT_EQ(header[2], "points");
  EXPECT_EQ(header[7], "encode_cpu_s");
  EXPECT_EQ(header[11], "decode_peak_mib");
  EXPECT_EQ(header[13], "encode_us_per_point");
  for (size_t r = 1; r < lines.size(); ++r) {
    const std::vector<std::string> cells = Split(lines[r], ',');
    ASSERT_EQ(cells.size(), 16u) << lines[r];
    EXPECT_EQ(cells[0], codecs[r - 1]);
    EXPECT_EQ(std::atof(cells[2].c_str()), points[r - 1]);
    EXPECT_EQ(cells[3], rows[r - 1].columns[1]);  // bytes as in the table
    EXPECT_GT(std::atof(cells[10].c_str()), 0);    // encode peak bytes per point
  }

  const std::string image = hftest::ReadFileBytes(svg);
  EXPECT_EQ(XmlProblem(image), "") << image;
  EXPECT_EQ(image.rfind("<svg xmlns=\"http://www.w3.org/2000/svg\"", 0), 0u);
  for (const char *label : {"input points", "time per point (µs)",
                            "peak memory per input point (bytes)", "heightfield encode",
                            "kd_tree decode", "target: 300 bytes per point", ">1k<", ">10k<"}) {
    EXPECT_NE(image.find(label), std::string::npos) << label;
  }
  EXPECT_EQ(image.find("not measured"), std::string::npos);
  // Two panels of four series (two codecs, encode and decode), two sizes each, finite points.
  size_t polylines = 0;
  for (size_t at = image.find("<polyline"); at != std::string::npos;
       at = image.find("<polyline", at + 1)) {
    ++polylines;
    const size_t begin = image.find("points=\"", at) + 8;
    const std::string coords = image.substr(begin, image.find('"', begin) - begin);
    std::istringstream in(coords);
    int pairs = 0;
    for (std::string pair; in >> pair; ++pairs) {
      const size_t comma = pair.find(',');
      ASSERT_NE(comma, std::string::npos) << pair;
      EXPECT_TRUE(std::isfinite(std::atof(pair.c_str())) &&
                  std::isfinite(std::atof(pair.c_str() + comma + 1)))
          << pair;
    }
    EXPECT_EQ(pairs, 2) << coords;
  }
  EXPECT_EQ(polylines, 8u);
}

TEST_F(BenchScaling, NoMemoryLeavesThePeaksOut) {
  const std::string svg = dir_ + "/s.svg";
  const auto run = RunCommand(bench_ + " -scaling 0.002 -bpp 1 -threads 1 -no_memory -svg " + svg);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const std::vector<TableRow> rows = TableRows(run.output);
  ASSERT_EQ(rows.size(), 2u) << run.output;
  EXPECT_EQ(rows[0].codec, "heightfield");
  EXPECT_LE(rows[0].Number(2), 1.0 + 1e-9);  // -bpp 1
  for (const TableRow &row : rows)
    for (int c : {7, 8, 9, 10}) EXPECT_EQ(row.columns[c], "-") << run.output;
  EXPECT_EQ(run.output.find("peaks at"), std::string::npos);
  const std::string image = hftest::ReadFileBytes(svg);
  EXPECT_EQ(XmlProblem(image), "") << image;
  EXPECT_NE(image.find("heightfield encode (not measured)"), std::string::npos) << image;
}

TEST_F(BenchScaling, FixedGridDensity) {
  // -scale pins the grid density: about that many decoded points per input point.
  const auto run = RunCommand(bench_ + " -scaling 0.003 -bpp 4 -scale 0.5 -threads 1 -no_memory");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const std::vector<TableRow> rows = TableRows(run.output);
  ASSERT_EQ(rows.size(), 2u) << run.output;
  EXPECT_NE(run.output.find("bpp=4,scale=0.5"), std::string::npos) << run.output;
  const double points = rows[0].Number(0), decoded = rows[0].Number(3);
  EXPECT_GT(decoded, 0.35 * points) << run.output;
  EXPECT_LT(decoded, 0.65 * points) << run.output;
}

TEST_F(BenchScaling, BadSizesAreRefused) {
  struct Case {
    std::string args, message;
  };
  const Case cases[] = {
      {"-scaling abc", "bad size 'abc' in -scaling"},
      {"-scaling 0.1x", "bad size '0.1x' in -scaling"},
      {"-scaling 0.1,,0.2", "bad size '' in -scaling"},
      {"-scaling 0", "-scaling size '0' is out of range"},
      {"-scaling 0.1,-2", "-scaling size '-2' is out of range"},
      {"-scaling 51", "-scaling size '51' is out of range"},
      {"-scaling nan", "bad size 'nan' in -scaling"},
      {"-scaling 0.00001", "-scaling size '0.00001' is below 100 points"},
      {"-scaling", "-scaling needs a value"},
      {"-scaling 0.002 -bpp 1,2", "-scaling takes one -bpp rate"},
      // "default" parses (0.25,1,4,8); the rate list stops it before anything runs.
      {"-scaling default -bpp 1,2", "-scaling takes one -bpp rate"},
      {"-scaling defaults", "bad size 'defaults' in -scaling"},
      {"-scaling 0.002 -i model.ply", "-scaling generates its surfaces; it takes no -i"},
      {"-scaling 0.002 -scale 0", "-scale takes a grid density in (0, 16], got '0'"},
      {"-scaling 0.002 -scale x", "-scale takes a grid density in (0, 16], got 'x'"},
      {"-i model.ply -scale 1", "-scale only applies to -scaling"},
      {"-scaling 0.002 -hf_cl 7,0", "-scaling takes one -hf_cl level"},
      {"-scaling 0.002 -hf_cl 11", "bad level '11' in -hf_cl (0..10)"},
      {"-scaling 0.002 -hf_cl x", "bad level 'x' in -hf_cl (0..10)"},
  };
  for (const Case &c : cases) {
    const auto run = RunCommand(bench_ + " " + c.args);
    EXPECT_EQ(run.exit_code, 1) << c.args << "\n" << run.output;
    EXPECT_NE(run.output.find("Error: " + c.message), std::string::npos)
        << c.args << "\n" << run.output;
    EXPECT_EQ(run.output.find("codec "), std::string::npos) << c.args << ": ran anyway";
  }
}

TEST_F(BenchScaling, HelpDescribesTheMode) {
  const auto help = RunCommand(bench_ + " -h");
  EXPECT_EQ(help.exit_code, 0);
  for (const char *text :
       {"-scaling LIST", "'default' = 0.25,1,4,8", "peak memory (MiB and bytes per input"})
    EXPECT_NE(help.output.find(text), std::string::npos) << text << "\n" << help.output;
}

// The checker itself: it must reject what it is there to catch.
TEST(BenchScalingXmlCheck, RejectsMalformedXml) {
  EXPECT_EQ(XmlProblem("<svg a=\"1\"><g><line/></g></svg>\n"), "");
  EXPECT_NE(XmlProblem("<svg><g></svg>"), "");
  EXPECT_NE(XmlProblem("<svg><text>a & b</text></svg>"), "");
  EXPECT_NE(XmlProblem("<svg a=\"1></svg>"), "");
  EXPECT_NE(XmlProblem("<svg></svg><svg></svg>"), "");
  EXPECT_NE(XmlProblem("<svg>"), "");
}

}  // namespace
