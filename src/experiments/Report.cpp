#include "winnav/experiments/Report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "winnav/core/AtomicFile.h"
#include "winnav/core/BoundedRead.h"
#include "winnav/core/Error.h"
#include "winnav/eval/TaskData.h"
#include "winnav/experiments/ResultsFile.h"
#include "winnav/io/JsonReader.h"
#include "winnav/knowledge/Adjacency.h"
#include "winnav/knowledge/LabelKnowledge.h"
#include "winnav/train/AgentTrainer.h"
#include "winnav/train/LocalityTrainer.h"
#include "winnav/viz/AdjacencyDrawing.h"
#include "winnav/viz/PlanDrawing.h"
#include "winnav/world/House.h"

namespace winnav::experiments {
namespace fs = std::filesystem;

namespace {

// ---- what the inputs hold -----------------------------------------------------------------

struct Found {
  std::vector<fs::path> agents, localities, roots, results;
  size_t size() const { return agents.size() + localities.size() + roots.size() + results.size(); }
};

bool isDatasetRoot(const fs::path& dir) { return fs::is_regular_file(dir / "connectivity" / "scans.txt"); }

void discover(const fs::path& dir, int32_t depth, Found& found) {
  std::error_code ec;
  if (fs::is_regular_file(dir / "config.json", ec)) {
    const io::Json config = io::readJsonFile(dir / "config.json");
    const io::Json train = config.contains("train") ? config["train"] : io::Json::object();
    if (train.contains("agent")) found.agents.push_back(dir);
    if (train.contains("grid") && train.contains("decoderDim")) found.localities.push_back(dir);
    return;
  }
  if (isDatasetRoot(dir)) {
    found.roots.push_back(dir);
    return;
  }
  if (depth >= 4) return;
  std::vector<fs::path> children;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (e.is_directory(ec) && e.path().filename() != "checkpoints") children.push_back(e.path());
  }
  std::sort(children.begin(), children.end());
  for (const auto& c : children) discover(c, depth + 1, found);
}

/// A run's row name: its folder below the input, without a trailing seedN (seeds share a row).
std::string runLabel(const fs::path& run, const fs::path& input) {
  fs::path rel = fs::weakly_canonical(run).lexically_relative(fs::weakly_canonical(input));
  if (rel.empty() || rel == ".") rel = run.filename();
  if (rel.filename().string().rfind("seed", 0) == 0 && rel.has_parent_path()) rel = rel.parent_path();
  return rel.string() == "." ? run.filename().string() : rel.string();
}

std::string dataRootOf(const fs::path& run) {
  const io::Json config = io::readJsonFile(run / "config.json");
  const io::JsonWhere where((run / "config.json").string());
  return io::asString(io::requireField(config, "data", where), where.field("data"));
}

// ---- page pieces ----------------------------------------------------------------------------

std::string escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string base64(const std::string& bytes) {
  static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (size_t i = 0; i < bytes.size(); i += 3) {
    const uint32_t b0 = static_cast<uint8_t>(bytes[i]);
    const uint32_t b1 = i + 1 < bytes.size() ? static_cast<uint8_t>(bytes[i + 1]) : 0;
    const uint32_t b2 = i + 2 < bytes.size() ? static_cast<uint8_t>(bytes[i + 2]) : 0;
    const uint32_t n = (b0 << 16) | (b1 << 8) | b2;
    out += table[(n >> 18) & 63];
    out += table[(n >> 12) & 63];
    out += i + 1 < bytes.size() ? table[(n >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? table[n & 63] : '=';
  }
  return out;
}

/// A Markdown table (header, rule, rows; a caption line before it is kept as a paragraph) as
/// HTML.
std::string markdownTableHtml(const std::string& md) {
  std::ostringstream html;
  std::istringstream in(md);
  std::string line;
  bool open = false, header = true;
  auto cells = [](const std::string& row) {
    std::vector<std::string> out;
    std::string cell;
    for (size_t i = 1; i < row.size(); ++i) {
      if (row[i] == '|') {
        const size_t a = cell.find_first_not_of(' '), b = cell.find_last_not_of(' ');
        out.push_back(a == std::string::npos ? "" : cell.substr(a, b - a + 1));
        cell.clear();
      } else {
        cell += row[i];
      }
    }
    return out;
  };
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    if (line[0] != '|') {
      if (open) html << "</table>\n";
      open = false;
      header = true;
      html << "<p class=\"caption\">" << escape(line) << "</p>\n";
      continue;
    }
    if (line.find("---") != std::string::npos && line.find_first_not_of("|-: ") == std::string::npos) continue;
    if (!open) html << "<table>\n";
    open = true;
    html << "<tr>";
    for (const auto& c : cells(line)) html << (header ? "<th>" : "<td>") << escape(c) << (header ? "</th>" : "</td>");
    html << "</tr>\n";
    header = false;
  }
  if (open) html << "</table>\n";
  return html.str();
}

struct Series {
  std::string name, colour;
  std::vector<double> x, y;
};

/// A line chart as inline SVG: axes with ticks, one polyline per series, a legend.
std::string svgChart(const std::string& title, const std::string& xLabel, const std::string& yLabel,
                     const std::vector<Series>& series) {
  constexpr double W = 560, H = 300, L = 58, R = 16, T = 34, B = 44;
  double x0 = 1e300, x1 = -1e300, y0 = 0, y1 = -1e300;
  for (const auto& s : series) {
    for (double v : s.x) x0 = std::min(x0, v), x1 = std::max(x1, v);
    for (double v : s.y) y1 = std::max(y1, v);
  }
  if (x1 <= x0) x1 = x0 + 1;
  if (y1 <= y0) y1 = y0 + 1;
  y1 *= 1.05;
  auto px = [&](double v) { return L + (v - x0) / (x1 - x0) * (W - L - R); };
  auto py = [&](double v) { return H - B - (v - y0) / (y1 - y0) * (H - T - B); };
  std::ostringstream svg;
  char buf[160];
  svg << "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"chart\" width=\"" << W << "\" height=\"" << H
      << "\" viewBox=\"0 0 " << W << " " << H << "\" role=\"img\" aria-label=\"" << escape(title) << "\">"
      << "<rect width=\"100%\" height=\"100%\" fill=\"#fff\"/>"
      << "<text x=\"" << W / 2 << "\" y=\"18\" text-anchor=\"middle\" font-size=\"14\">" << escape(title) << "</text>";
  for (int k = 0; k <= 4; ++k) {
    const double yv = y0 + (y1 - y0) * k / 4, xv = x0 + (x1 - x0) * k / 4;
    std::snprintf(buf, sizeof buf, "%.3g", yv);
    svg << "<line x1=\"" << L << "\" x2=\"" << W - R << "\" y1=\"" << py(yv) << "\" y2=\"" << py(yv)
        << "\" stroke=\"#e4e4e4\"/><text x=\"" << L - 6 << "\" y=\"" << py(yv) + 4
        << "\" text-anchor=\"end\" font-size=\"11\">" << buf << "</text>";
    // Iterations read as whole numbers (12000, not 1.2e+04).
    std::snprintf(buf, sizeof buf, std::abs(x1) >= 1000 ? "%.0f" : "%.4g", xv);
    svg << "<text x=\"" << px(xv) << "\" y=\"" << H - B + 16 << "\" text-anchor=\"middle\" font-size=\"11\">" << buf
        << "</text>";
  }
  svg << "<line x1=\"" << L << "\" y1=\"" << H - B << "\" x2=\"" << W - R << "\" y2=\"" << H - B
      << "\" stroke=\"#333\"/><line x1=\"" << L << "\" y1=\"" << T << "\" x2=\"" << L << "\" y2=\"" << H - B
      << "\" stroke=\"#333\"/>"
      << "<text x=\"" << (L + W - R) / 2 << "\" y=\"" << H - 8 << "\" text-anchor=\"middle\" font-size=\"12\">"
      << escape(xLabel) << "</text><text transform=\"translate(14," << (T + H - B) / 2
      << ") rotate(-90)\" text-anchor=\"middle\" font-size=\"12\">" << escape(yLabel) << "</text>";
  double legendX = L + 8, legendY = T + 2;
  for (const auto& s : series) {
    const double width = 22 + 6.2 * static_cast<double>(s.name.size());
    if (legendX + width > W - R && legendX > L + 8) legendX = L + 8, legendY += 14;  // next legend row
    svg << "<polyline fill=\"none\" stroke=\"" << s.colour << "\" stroke-width=\"1.8\" points=\"";
    for (size_t i = 0; i < s.x.size(); ++i) svg << px(s.x[i]) << "," << py(s.y[i]) << " ";
    svg << "\"/>";
    if (s.x.size() == 1) svg << "<circle cx=\"" << px(s.x[0]) << "\" cy=\"" << py(s.y[0]) << "\" r=\"3\" fill=\"" << s.colour << "\"/>";
    svg << "<rect x=\"" << legendX << "\" y=\"" << legendY << "\" width=\"10\" height=\"10\" fill=\"" << s.colour
        << "\"/><text x=\"" << legendX + 14 << "\" y=\"" << legendY + 9 << "\" font-size=\"11\">" << escape(s.name)
        << "</text>";
    legendX += width;
  }
  svg << "</svg>";
  return svg.str();
}

/// The window smoothed() uses: a hundredth of the series, at least 1.
size_t smoothingWindow(size_t values) { return std::max<size_t>(1, values / 100); }

/// Running mean over smoothingWindow values, for per-iteration series.
std::vector<double> smoothed(const std::vector<double>& v) {
  const size_t window = smoothingWindow(v.size());
  std::vector<double> out(v.size());
  double sum = 0;
  for (size_t i = 0; i < v.size(); ++i) {
    sum += v[i];
    if (i >= window) sum -= v[i - window];
    out[i] = sum / static_cast<double>(std::min(i + 1, window));
  }
  return out;
}

/// One bar group of svgBarChart: a label and, per series, a mean and a std (none: no bar).
struct BarGroup {
  std::string label;
  std::vector<std::optional<std::pair<double, double>>> values;
};

/// A horizontal bar chart as inline SVG: one group of bars per label (labels on the left, a long
/// one cut in the middle, the whole label as the bars' tooltip), one bar per series with a
/// whisker of ± std, an x axis from 0 with round ticks, a legend.
std::string svgBarChart(const std::string& title, const std::string& xLabel, const std::vector<Series>& series,
                        const std::vector<BarGroup>& groups) {
  constexpr double W = 960, L = 400, R = 24, T = 46, B = 40, bar = 11, gap = 8;
  const double groupH = bar * static_cast<double>(series.size()) + gap;
  const double H = T + B + groupH * static_cast<double>(groups.size());
  double x1 = 0;
  for (const auto& g : groups) {
    for (const auto& v : g.values) {
      if (v) x1 = std::max(x1, v->first + v->second);
    }
  }
  // Ticks at a round step (1, 2 or 5 times a power of ten), about five of them.
  const double raw = std::max(x1, 1e-9) / 5, power = std::pow(10.0, std::floor(std::log10(raw)));
  const double step = power * (raw <= power ? 1 : raw <= 2 * power ? 2 : raw <= 5 * power ? 5 : 10);
  const int ticks = std::max(1, static_cast<int>(std::ceil(std::max(x1, 1e-9) / step - 1e-9)));
  x1 = step * ticks;
  auto px = [&](double v) { return L + v / x1 * (W - L - R); };
  std::ostringstream svg;
  char buf[64];
  svg << "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"chart\" width=\"" << W << "\" height=\"" << H
      << "\" viewBox=\"0 0 " << W << " " << H << "\" role=\"img\" aria-label=\"" << escape(title) << "\">"
      << "<rect width=\"100%\" height=\"100%\" fill=\"#fff\"/>"
      << "<text x=\"" << W / 2 << "\" y=\"18\" text-anchor=\"middle\" font-size=\"14\">" << escape(title) << "</text>";
  for (int k = 0; k <= ticks; ++k) {
    const double xv = step * k;
    std::snprintf(buf, sizeof buf, "%g", xv);
    svg << "<line x1=\"" << px(xv) << "\" x2=\"" << px(xv) << "\" y1=\"" << T - 4 << "\" y2=\"" << H - B
        << "\" stroke=\"#e4e4e4\"/><text x=\"" << px(xv) << "\" y=\"" << H - B + 14
        << "\" text-anchor=\"middle\" font-size=\"11\">" << buf << "</text>";
  }
  svg << "<line x1=\"" << L << "\" y1=\"" << T - 4 << "\" x2=\"" << L << "\" y2=\"" << H - B << "\" stroke=\"#333\"/>"
      << "<text x=\"" << (L + W - R) / 2 << "\" y=\"" << H - 8 << "\" text-anchor=\"middle\" font-size=\"12\">"
      << escape(xLabel) << "</text>";
  double legendX = L;
  for (const auto& s : series) {
    svg << "<rect x=\"" << legendX << "\" y=\"26\" width=\"10\" height=\"10\" fill=\"" << s.colour << "\"/><text x=\""
        << legendX + 14 << "\" y=\"35\" font-size=\"11\">" << escape(s.name) << "</text>";
    legendX += 22 + 6.2 * static_cast<double>(s.name.size());
  }
  for (size_t g = 0; g < groups.size(); ++g) {
    const double y = T + groupH * static_cast<double>(g);
    const std::string& label = groups[g].label;
    // Labels of one file often differ only at the end: keep both ends of a long one.
    const std::string shown = label.size() > 64 ? label.substr(0, 30) + "..." + label.substr(label.size() - 31) : label;
    svg << "<text x=\"" << L - 6 << "\" y=\"" << y + groupH / 2 + 2 << "\" text-anchor=\"end\" font-size=\"11\"><title>"
        << escape(label) << "</title>" << escape(shown) << "</text>";
    for (size_t k = 0; k < series.size() && k < groups[g].values.size(); ++k) {
      const auto& v = groups[g].values[k];
      if (!v) continue;
      const double top = y + bar * static_cast<double>(k), mid = top + (bar - 1) / 2;
      std::snprintf(buf, sizeof buf, "%.1f ± %.1f", v->first, v->second);
      svg << "<rect x=\"" << L << "\" y=\"" << top << "\" width=\"" << px(v->first) - L << "\" height=\"" << bar - 1
          << "\" fill=\"" << series[k].colour << "\"><title>" << escape(label) << ", " << escape(series[k].name) << ": " << buf
          << "</title></rect>";
      if (v->second > 0) {
        svg << "<line x1=\"" << px(v->first - v->second) << "\" x2=\"" << px(v->first + v->second) << "\" y1=\"" << mid
            << "\" y2=\"" << mid << "\" stroke=\"#222\"/>";
      }
    }
  }
  svg << "</svg>";
  return svg.str();
}

/// The report as it is assembled: HTML and Markdown side by side, images under img/. It is
/// written into a staging folder beside OUT (.NAME.partial) and moved into OUT only by write(),
/// so that a report that fails half way leaves OUT, and an earlier report there, as they were.
class Page {
 public:
  explicit Page(const fs::path& out) : final_(out.filename().empty() ? out.parent_path() : out) {
    out_ = final_.parent_path() / ("." + final_.filename().string() + ".partial");
    fs::remove_all(out_);  // left by a report that was killed
    fs::create_directories(out_ / "img");
  }
  Page(const Page&) = delete;
  Page& operator=(const Page&) = delete;
  ~Page() {
    std::error_code ec;
    fs::remove_all(out_, ec);
  }

  void heading(int level, const std::string& text) {
    html_ << "<h" << level << ">" << escape(text) << "</h" << level << ">\n";
    md_ << std::string(static_cast<size_t>(level), '#') << ' ' << text << "\n\n";
  }
  void paragraph(const std::string& text) {
    html_ << "<p>" << escape(text) << "</p>\n";
    md_ << text << "\n\n";
  }
  void table(const std::string& markdown) {
    html_ << markdownTableHtml(markdown);
    md_ << markdown << "\n";
    ++tables_;
  }
  void chart(const std::string& name, const std::string& svg) {
    writeFileAtomically(out_ / "img" / (name + ".svg"), svg);
    html_ << "<figure>" << svg << "</figure>\n";
    md_ << "![" << name << "](img/" << name << ".svg)\n\n";
    ++images_;
  }
  /// A PNG already written under OUT/img/, embedded in the page.
  void picture(const std::string& file, const std::string& caption) {
    const std::string bytes = readTextBounded(out_ / "img" / file);
    html_ << "<figure><img alt=\"" << escape(caption) << "\" src=\"data:image/png;base64," << base64(bytes)
          << "\"><figcaption>" << escape(caption) << "</figcaption></figure>\n";
    md_ << "![" << caption << "](img/" << file << ")\n\n";
    ++images_;
  }
  /// HTML as given, and its Markdown (may be empty).
  void raw(const std::string& html, const std::string& markdown = "") {
    html_ << html;
    if (!markdown.empty()) md_ << markdown << "\n\n";
  }
  fs::path img(const std::string& file) const { return out_ / "img" / file; }

  std::pair<fs::path, fs::path> write(const std::string& title) {
    std::ostringstream page;
    page << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" << escape(title)
         << "</title>\n<style>\n"
            "body{font-family:system-ui,sans-serif;max-width:1200px;margin:24px auto;padding:0 16px;color:#222}\n"
            "table{border-collapse:collapse;margin:8px 0 16px;font-size:14px}\n"
            "th,td{border:1px solid #ccc;padding:3px 8px;text-align:right}th{background:#f2f2f2}\n"
            "td:first-child,th:first-child{text-align:left}\n"
            "figure{display:inline-block;margin:8px;vertical-align:top}img{max-width:100%;border:1px solid #ddd}\n"
            "figcaption{font-size:13px;max-width:560px}.caption{font-style:italic}\n"
            ".ok{color:#1a7f37}.fail{color:#b42318}\n</style></head>\n<body>\n"
         << html_.str()
         // Marks, for tests and for a person, how many of the page's images decoded.
         << "<script>\nwindow.addEventListener('load',function(){var imgs=document.images,ok=0;"
            "for(var i=0;i<imgs.length;i++){if(imgs[i].complete&&imgs[i].naturalWidth>0)ok++;}"
            "document.body.setAttribute('data-images-decoded',ok+'/'+imgs.length);});\n</script>\n"
         << "</body></html>\n";
    writeFileAtomically(out_ / "index.html", page.str());
    writeFileAtomically(out_ / "report.md", "# " + title + "\n\n" + md_.str());
    // Into OUT: each image and then the two pages, each one rename replacing the file it meets.
    fs::create_directories(final_ / "img");
    for (const auto& image : fs::directory_iterator(out_ / "img")) {
      fs::rename(image.path(), final_ / "img" / image.path().filename());
    }
    for (const char* file : {"index.html", "report.md"}) fs::rename(out_ / file, final_ / file);
    return {final_ / "index.html", final_ / "report.md"};
  }
  int32_t tables() const { return tables_; }
  int32_t images() const { return images_; }

 private:
  fs::path final_, out_;  // OUT, and the staging folder the page is written into
  std::ostringstream html_, md_;
  int32_t tables_ = 0, images_ = 0;
};

std::string slug(const std::string& s) {
  std::string out;
  for (char c : s) out += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  return out;
}

// ---- sections -------------------------------------------------------------------------------

void agentCurves(Page& page, const fs::path& run, const std::string& label) {
  std::vector<double> iterations, losses, agreement, trainSr;
  std::vector<double> agreementAt, trainSrAt;
  Series seenSr{"val_seen SR", "#1f77b4", {}, {}}, unseenSr{"val_unseen SR", "#d62728", {}, {}},
      seenSpl{"val_seen SPL", "#7fb2dc", {}, {}}, unseenSpl{"val_unseen SPL", "#f29a9b", {}, {}};
  for (const io::Json& j : jsonLines(run / "log.jsonl")) {
    if (!j.contains("iteration")) continue;
    const double it = j["iteration"].get<double>();
    if (j.contains("train")) {
      const io::Json& t = j["train"];
      if (t.contains("loss")) {
        iterations.push_back(it);
        losses.push_back(t["loss"].get<double>());
      }
      if (t.contains("teacher_agreement")) agreementAt.push_back(it), agreement.push_back(t["teacher_agreement"].get<double>());
      if (t.contains("train_sr")) trainSrAt.push_back(it), trainSr.push_back(t["train_sr"].get<double>());
    }
    for (auto [split, sr, spl] : {std::tuple{"val_seen", &seenSr, &seenSpl}, std::tuple{"val_unseen", &unseenSr, &unseenSpl}}) {
      if (!j.contains(split)) continue;
      sr->x.push_back(it);
      sr->y.push_back(j[split]["sr"].get<double>());
      spl->x.push_back(it);
      spl->y.push_back(j[split]["spl"].get<double>());
    }
  }
  if (!losses.empty()) {
    const size_t window = smoothingWindow(losses.size());
    page.chart(slug(label) + "_loss",
               svgChart(label + ": training loss" + (window > 1 ? " (mean of " + std::to_string(window) + " iterations)" : ""),
                        "iteration", "loss", {{"loss", "#444", iterations, smoothed(losses)}}));
  }
  std::vector<Series> success;
  for (const Series* s : {&seenSr, &unseenSr, &seenSpl, &unseenSpl}) {
    if (!s->x.empty()) success.push_back(*s);
  }
  if (!agreement.empty()) {
    success.push_back({"teacher's action chosen (train)", "#2ca02c", agreementAt, smoothed(agreement)});
  }
  if (!trainSr.empty()) success.push_back({"train SR", "#9467bd", trainSrAt, smoothed(trainSr)});
  if (!success.empty()) page.chart(slug(label) + "_sr", svgChart(label + ": success", "iteration", "percent", success));
}

void localitySection(Page& page, const fs::path& run, const std::string& label, int32_t views) {
  page.heading(3, "Locality Predictor: " + label);
  Series pred{"predictor", "#d62728", {}, {}}, prior{"prior only", "#7f7f7f", {}, {}},
      visible{"visible only", "#1f77b4", {}, {}};
  std::vector<double> epochs, loss;
  std::ostringstream md;
  md << "| epoch | mIoU predictor | mIoU prior only | mIoU visible only | accuracy | hidden-cell accuracy |\n"
     << "|---|---:|---:|---:|---:|---:|\n";
  char buf[256];
  for (const io::Json& j : jsonLines(run / "log.jsonl")) {
    if (!j.contains("epoch") || !j.contains("val_unseen")) continue;
    const double e = j["epoch"].get<double>();
    const io::Json& v = j["val_unseen"];
    auto miou = [&](const char* who) { return 100 * v[who]["miou"].get<double>(); };
    pred.x.push_back(e), pred.y.push_back(miou("predictor"));
    prior.x.push_back(e), prior.y.push_back(miou("prior_only"));
    visible.x.push_back(e), visible.y.push_back(miou("visible_only"));
    if (j.contains("train_loss")) epochs.push_back(e), loss.push_back(j["train_loss"].get<double>());
    std::snprintf(buf, sizeof buf, "| %d%s | %.1f | %.1f | %.1f | %.1f | %.1f |\n", static_cast<int>(e),
                  j.value("best", false) ? " (best)" : "", miou("predictor"), miou("prior_only"), miou("visible_only"),
                  100 * v["predictor"]["accuracy"].get<double>(), 100 * v["predictor"]["hidden_accuracy"].get<double>());
    md << buf;
  }
  WINNAV_CHECK(!pred.x.empty(), (run / "log.jsonl").string(), ": no validated epoch");
  page.table("val_unseen, percent\n" + md.str());
  page.chart(slug(label) + "_miou", svgChart(label + ": val_unseen mIoU", "epoch", "percent", {pred, prior, visible}));
  if (!loss.empty()) page.chart(slug(label) + "_loss", svgChart(label + ": training loss", "epoch", "loss", {{"loss", "#444", epochs, loss}}));
  // Predicted next to the ground truth at the starts of the first val_unseen paths.
  const std::string root = dataRootOf(run);
  const io::Json config = io::readJsonFile(run / "config.json");
  const io::Task task = io::parseTask(config["train"].value("task", std::string("r2r")));
  const eval::TaskData data = eval::TaskData::load(root, task, "val_unseen", eval::TaskData::Use::kScore);
  std::set<int32_t> records;
  int32_t drawn = 0;
  for (size_t i = 0; i < data.episodes.size() && drawn < views; ++i) {
    const sim::Episode& ep = data.episodes[i];
    if (!records.insert(ep.record).second) continue;
    const graph::NavGraph& g = data.graphs.graph(ep.scanIndex);
    const std::string file = slug(label) + "_map" + std::to_string(drawn) + ".png";
    train::showLocalityPrediction(root, run, g.scan(), g.viewpointId(ep.start), ep.headingRad, page.img(file));
    page.picture(file, "ground-truth (left) and predicted (right) locality map at the start of " + ep.instrId +
                           " (scan " + g.scan() + ")");
    ++drawn;
  }
}

/// The navigation graph of a scan, top down, with a reference path and an agent's, as SVG.
std::string graphSvg(const graph::NavGraph& g, const std::vector<graph::NodeId>& reference,
                     const std::vector<graph::NodeId>& taken, const std::string& title) {
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (graph::NodeId n = 0; n < g.numNodes(); ++n) {
    const auto& p = g.position(n);
    x0 = std::min(x0, p.x), x1 = std::max(x1, p.x), y0 = std::min(y0, p.y), y1 = std::max(y1, p.y);
  }
  const double scale = 520.0 / std::max({x1 - x0, y1 - y0, 1.0});
  const double W = (x1 - x0) * scale + 40, H = (y1 - y0) * scale + 60;
  auto px = [&](graph::NodeId n) { return 20 + (g.position(n).x - x0) * scale; };
  auto py = [&](graph::NodeId n) { return 40 + (y1 - g.position(n).y) * scale; };  // north up
  std::ostringstream svg;
  svg << "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"chart\" width=\"" << W << "\" height=\"" << H
      << "\" role=\"img\" aria-label=\"" << escape(title) << "\"><rect width=\"100%\" height=\"100%\" fill=\"#fff\"/>"
      << "<text x=\"10\" y=\"18\" font-size=\"13\">" << escape(title) << "</text>";
  for (graph::NodeId n = 0; n < g.numNodes(); ++n) {
    for (graph::NodeId m : g.neighbours(n)) {
      if (m > n) svg << "<line x1=\"" << px(n) << "\" y1=\"" << py(n) << "\" x2=\"" << px(m) << "\" y2=\"" << py(m) << "\" stroke=\"#ccc\"/>";
    }
  }
  for (graph::NodeId n = 0; n < g.numNodes(); ++n) svg << "<circle cx=\"" << px(n) << "\" cy=\"" << py(n) << "\" r=\"2.5\" fill=\"#4a6fb0\"/>";
  auto polyline = [&](const std::vector<graph::NodeId>& path, const char* colour, double width) {
    svg << "<polyline fill=\"none\" stroke=\"" << colour << "\" stroke-width=\"" << width << "\" stroke-linejoin=\"round\" points=\"";
    for (graph::NodeId n : path) svg << px(n) << "," << py(n) << " ";
    svg << "\"/>";
  };
  polyline(reference, "#78afef", 7);
  polyline(taken, "#eb6e14", 3);
  if (!reference.empty()) {
    svg << "<circle cx=\"" << px(reference.front()) << "\" cy=\"" << py(reference.front()) << "\" r=\"7\" fill=\"#1eaa3c\"/>"
        << "<rect x=\"" << px(reference.back()) - 6 << "\" y=\"" << py(reference.back()) - 6
        << "\" width=\"12\" height=\"12\" fill=\"#d22828\"/>";
  }
  svg << "</svg>";
  return svg.str();
}

void episodesSection(Page& page, const fs::path& run, const std::string& label, int32_t count) {
  const std::string root = dataRootOf(run);
  const io::Json config = io::readJsonFile(run / "config.json");
  const io::Task task = io::parseTask(config["train"].value("task", std::string("r2r")));
  const eval::TaskData data = eval::TaskData::load(root, task, "val_unseen", eval::TaskData::Use::kScore);
  // Instructions of different paths: the split lists a path's instructions together.
  std::vector<size_t> chosen;
  std::set<int32_t> records;
  size_t needed = 0;
  for (size_t i = 0; i < data.episodes.size() && static_cast<int32_t>(chosen.size()) < count; ++i) {
    if (records.insert(data.episodes[i].record).second) chosen.push_back(i), needed = i + 1;
  }
  train::RunOverrides firstPaths;
  firstPaths.maxEpisodes = static_cast<int32_t>(needed);
  const auto predictions = train::runTrainedAgent(root, run, "val_unseen", firstPaths);
  const std::string locality = config["train"].value("locality", std::string());
  // Only the WIN agents read the map (the others' configs name a map source they ignore).
  const std::string agent = config["train"].value("agent", std::string());
  const bool usesMap = agent.rfind("win-", 0) == 0 && config["train"].value("map", std::string("none")) != "none";
  const bool procedural = fs::exists(fs::path(root) / "world.json");
  for (size_t k = 0; k < chosen.size(); ++k) {
    const sim::Episode& ep = data.episodes[chosen[k]];
    const graph::NavGraph& g = data.graphs.graph(ep.scanIndex);
    std::vector<graph::NodeId> taken;
    for (const auto& p : predictions[chosen[k]].trajectory) {
      if (auto n = g.find(p.viewpoint); n && (taken.empty() || taken.back() != *n)) taken.push_back(*n);
    }
    const double ne = taken.empty() ? std::nan("") : g.distanceM(taken.back(), ep.goal);
    bool success = ne < 3.0;
    std::string grounding;
    if (task == io::Task::kReverie && data.objects && ep.objId && !taken.empty()) {
      // REVERIE: success is a stop where the goal object is visible; then the object chosen.
      const auto& goals = data.objects->goalNodes(ep.scanIndex, *ep.objId);
      success = std::binary_search(goals.begin(), goals.end(), taken.back());
      const int64_t picked = predictions[chosen[k]].predObjId.value_or(-1);
      grounding = picked == *ep.objId ? "; picked the goal object " + std::to_string(picked)
                                      : "; picked object " + std::to_string(picked) + ", the goal is " + std::to_string(*ep.objId);
    }
    const std::string& instruction = data.episodes.records()[static_cast<size_t>(ep.record)].instructions[static_cast<size_t>(ep.instruction)];
    char outcome[240];
    std::snprintf(outcome, sizeof outcome, "%s: stopped %.1f m from the goal after %zu moves%s", success ? "success" : "failure",
                  ne, taken.size() > 0 ? taken.size() - 1 : 0, grounding.c_str());
    page.raw("<div class=\"episode\"><p><b>" + escape(label + ", " + ep.instrId) + "</b> (scan " + escape(g.scan()) +
                 ") <span class=\"" + (success ? "ok" : "fail") + "\">" + escape(outcome) + "</span><br>&ldquo;" +
                 escape(instruction) + "&rdquo;</p>\n",
             "**" + label + ", " + ep.instrId + "** (scan " + g.scan() + "): " + outcome + ". \"" + instruction + "\"");
    const std::string title = ep.instrId + ": reference (blue), the agent (orange)";
    if (procedural) {
      const world::House house = world::readHouse(fs::path(root) / "houses" / (g.scan() + ".json"));
      viz::PlanOverlay overlay;
      for (graph::NodeId n = 0; n < g.numNodes(); ++n) overlay.viewpoints.push_back({g.position(n).x, g.position(n).y, g.position(n).z});
      for (graph::NodeId n = 0; n < g.numNodes(); ++n) {
        for (graph::NodeId m : g.neighbours(n)) {
          if (m > n) overlay.edges.emplace_back(n, m);
        }
      }
      overlay.path.assign(taken.begin(), taken.end());
      overlay.referencePath.assign(ep.path.begin(), ep.path.end());
      const std::string file = slug(label) + "_episode" + std::to_string(k) + ".png";
      viz::drawPlan(house, overlay, page.img(file), 30);
      page.picture(file, title);
    } else {
      page.chart(slug(label) + "_episode" + std::to_string(k), graphSvg(g, ep.path, taken, title));
    }
    if (usesMap && !locality.empty() && fs::exists(fs::path(locality) / "best.pt")) {
      const std::string file = slug(label) + "_belief" + std::to_string(k) + ".png";
      train::showLocalityPrediction(root, locality, g.scan(), g.viewpointId(ep.start), ep.headingRad, page.img(file));
      page.picture(file, "the locality map the agent's predictor gave at the start (right), next to the ground truth (left)");
    }
    page.raw("</div>\n");
  }
}

/// A results file (docs/results/*.json): its caption and table, as the README shows them, and a
/// bar chart of SR (predictor files: mIoU) per row, mean ± std over the seeds, one bar per split.
void resultsSection(Page& page, const fs::path& file) {
  const io::Json results = io::readJsonFile(file);
  page.heading(3, file.filename().string());
  page.table(resultsMarkdown(results, file.string()));  // checks every row and field
  const io::Json& rows = results["rows"];
  if (rows.empty()) return;
  const bool locality = rows[0].value("task", std::string()) == "locality";
  const std::string metric = locality ? "miou" : "sr";
  const std::vector<std::string> colours{"#1f77b4", "#d62728", "#2ca02c", "#9467bd"};
  std::vector<Series> series;
  std::vector<BarGroup> groups;
  for (const io::Json& row : rows) {
    const std::string split = row["split"].get<std::string>();
    // Predictor files hold several grids under one label.
    const std::string label = row["label"].get<std::string>() +
                              (locality ? ", " + std::to_string(row["grid"].get<int>()) + "x" +
                                              std::to_string(row["grid"].get<int>())
                                        : "");
    size_t k = 0;
    while (k < series.size() && series[k].name != split) ++k;
    if (k == series.size()) series.push_back({split, colours[k % colours.size()], {}, {}});
    // A label's rows form one group, until a split comes again (the same label at another grid).
    if (groups.empty() || groups.back().label != label ||
        (groups.back().values.size() > k && groups.back().values[k])) {
      groups.push_back({label, {}});
    }
    auto& values = groups.back().values;
    if (values.size() <= k) values.resize(k + 1);
    const io::Json& m = row[metric];
    values[k] = std::pair{m["mean"].get<double>(), m.value("std", 0.0)};
  }
  page.chart(slug(file.stem().string()) + "_" + metric,
             svgBarChart(file.stem().string() + ": " + (locality ? "mIoU" : "SR") + " per row (mean ± std over seeds)",
                         locality ? "mIoU (%)" : "success rate (%)", series, groups));
}

}  // namespace

ReportResult writeReport(const ReportConfig& config, const std::function<void(const std::string&)>& progress) {
  WINNAV_CHECK(!config.inputs.empty(), "report: give at least one run folder (--runs)");
  Found found;
  std::map<fs::path, fs::path> inputOf;
  for (const fs::path& input : config.inputs) {
    std::error_code ec;
    if (fs::is_regular_file(input, ec)) {
      WINNAV_CHECK(input.extension() == ".json", "--runs ", input.string(),
                   ": a file, and not a results file (docs/results/NAME.json)");
      found.results.push_back(input);
      continue;
    }
    WINNAV_CHECK(fs::is_directory(input, ec), "--runs ", input.string(), ": no such folder or results file");
    const size_t before = found.size();
    discover(input, 0, found);
    WINNAV_CHECK(found.size() > before, "--runs ", input.string(), ": holds no agent run, predictor run or dataset root");
    for (const auto& r : found.agents) inputOf.emplace(r, input);
    for (const auto& r : found.localities) inputOf.emplace(r, input);
  }
  // The worlds given and those the runs were trained on, for the adjacency heat maps: each once,
  // however its path is spelled (`../data/mp3d` and `/abs/data/mp3d` are one world).
  std::vector<fs::path> roots;
  const auto addRoot = [&roots](const fs::path& root) {
    std::error_code ec;
    const bool known = std::any_of(roots.begin(), roots.end(),
                                   [&](const fs::path& r) { return fs::equivalent(r, root, ec); });
    if (!known && isDatasetRoot(root)) roots.push_back(root);
  };
  for (const auto& root : found.roots) addRoot(root);
  for (const auto* runs : {&found.agents, &found.localities}) {
    for (const auto& r : *runs) addRoot(dataRootOf(r));
  }
  Page page(config.out);
  std::time_t now = std::time(nullptr);
  char when[64];
  std::strftime(when, sizeof when, "%Y-%m-%d %H:%M UTC", std::gmtime(&now));
  page.heading(1, "winnav report");
  std::string inputs;
  for (const auto& i : config.inputs) inputs += (inputs.empty() ? "" : ", ") + i.string();
  page.paragraph("Written " + std::string(when) + " from " + inputs + ": " + std::to_string(found.agents.size()) +
                 " agent run(s), " + std::to_string(found.localities.size()) + " predictor run(s), " +
                 std::to_string(roots.size()) + " world(s), " + std::to_string(found.results.size()) +
                 " results file(s).");
  ReportResult result;
  if (!found.results.empty()) page.heading(2, "Results files");
  for (const auto& file : found.results) {
    progress("report: results file " + file.string());
    resultsSection(page, file);
  }
  if (!found.agents.empty()) {
    page.heading(2, "Navigation agents");
    std::vector<RunRecord> records;
    for (const auto& r : found.agents) records.push_back(readRunRecord(r, runLabel(r, inputOf[r])));
    // A table per task: their metrics differ.
    for (const io::Task task : {io::Task::kR2R, io::Task::kReverie}) {
      std::vector<RunRecord> mine;
      for (const RunRecord& r : records) {
        if (r.task == task) mine.push_back(r);
      }
      if (mine.empty()) continue;
      page.table(resultsMarkdown(resultsJson("report", std::string(task == io::Task::kR2R ? "R2R" : "REVERIE") +
                                                           ": best.pt of each run; runs sharing a name are seeds (mean ± std)",
                                             mine),
                                 "report"));
    }
    std::set<std::string> curvesDrawn;
    for (size_t i = 0; i < found.agents.size(); ++i) {
      const std::string label = records[i].label + (curvesDrawn.count(records[i].label) ? " (" + found.agents[i].filename().string() + ")" : "");
      curvesDrawn.insert(records[i].label);
      progress("report: " + label + ": learning curves, " + std::to_string(config.episodes) + " val_unseen episodes");
      page.heading(3, label);
      agentCurves(page, found.agents[i], label);
      if (config.episodes > 0) episodesSection(page, found.agents[i], label, config.episodes);
    }
  }
  for (const auto& r : found.localities) {
    progress("report: predictor " + r.string());
    localitySection(page, r, runLabel(r, inputOf[r]), config.localityViews);
  }
  if (!roots.empty()) page.heading(2, "Room adjacency (Locality Knowledge of the train scans)");
  for (const auto& root : roots) {
    progress("report: adjacency of " + root.string());
    const auto a = knowledge::adjacencyFromKnowledge(knowledge::buildFromLabels(root), knowledge::trainScans(root));
    const std::string file = "adjacency_" + slug(root.filename().string()) + ".png";
    viz::drawAdjacencyHeatmap(a, "Room adjacency, train scans of " + root.string(), page.img(file));
    page.picture(file, "P(neighbour type | room type) in the train scans of " + root.string());
  }
  result.agentRuns = static_cast<int32_t>(found.agents.size());
  result.localityRuns = static_cast<int32_t>(found.localities.size());
  result.worlds = static_cast<int32_t>(roots.size());
  result.resultsFiles = static_cast<int32_t>(found.results.size());
  result.tables = page.tables();
  result.images = page.images();
  std::tie(result.html, result.markdown) = page.write("winnav report");
  return result;
}

}  // namespace winnav::experiments
