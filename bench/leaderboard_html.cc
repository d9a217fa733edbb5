// index.html: one static page, no network. Sortable tables (click a header;
// "#sort=TABLE:COLUMN[:desc]" in the address sorts on load, by clicking that
// header), inline SVG plots, and the reproduce command of every row.
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <set>

#include "bench/leaderboard_model.h"

namespace occ::lb {
namespace {

std::string Esc(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '&':
        out += "&amp;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string Num(double v, int decimals = 2) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

const char* const kColors[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd",
                               "#ff7f0e", "#17becf", "#8c564b", "#e377c2"};

struct Series {
  std::string name;
  std::vector<std::optional<double>> y;  // per x category
};

// A line chart over categorical x, y in [0, y_max].
std::string LineChart(const std::string& id, const std::string& title, const std::string& x_title,
                      const std::string& y_title, const std::vector<std::string>& xs,
                      const std::vector<Series>& series, double y_max = 100) {
  const double W = 520, H = 300, L = 50, R = 140, T = 30, B = 45;
  const double pw = W - L - R, ph = H - T - B;
  auto X = [&](size_t i) {
    return xs.size() == 1 ? L + pw / 2 : L + pw * double(i) / double(xs.size() - 1);
  };
  auto Y = [&](double v) { return T + ph * (1 - std::clamp(v / y_max, 0.0, 1.0)); };
  std::string s = "<figure class=\"plot\" id=\"" + Esc(id) +
                  "\"><svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + Num(W, 0) +
                  "\" height=\"" + Num(H, 0) + "\" viewBox=\"0 0 " + Num(W, 0) + " " + Num(H, 0) +
                  "\" role=\"img\"><title>" + Esc(title) + "</title>";
  s += "<text x=\"" + Num(L, 0) + "\" y=\"18\" class=\"pt\">" + Esc(title) + "</text>";
  for (int k = 0; k <= 4; ++k) {
    const double v = y_max * k / 4, y = Y(v);
    s += "<line x1=\"" + Num(L) + "\" x2=\"" + Num(L + pw) + "\" y1=\"" + Num(y) + "\" y2=\"" +
         Num(y) + "\" class=\"grid\"/><text x=\"" + Num(L - 6) + "\" y=\"" + Num(y + 4) +
         "\" class=\"ax\" text-anchor=\"end\">" + Num(v, 0) + "</text>";
  }
  for (size_t i = 0; i < xs.size(); ++i) {
    s += "<text x=\"" + Num(X(i)) + "\" y=\"" + Num(T + ph + 16) +
         "\" class=\"ax\" text-anchor=\"middle\">" + Esc(xs[i]) + "</text>";
  }
  s += "<text x=\"" + Num(L + pw / 2) + "\" y=\"" + Num(H - 6) +
       "\" class=\"ax\" text-anchor=\"middle\">" + Esc(x_title) + "</text>";
  s += "<text x=\"12\" y=\"" + Num(T + ph / 2) +
       "\" class=\"ax\" text-anchor=\"middle\" transform=\"rotate(-90 12 " + Num(T + ph / 2) +
       ")\">" + Esc(y_title) + "</text>";
  for (size_t k = 0; k < series.size(); ++k) {
    const char* color = kColors[k % 8];
    std::string pts;
    std::string dots;
    for (size_t i = 0; i < series[k].y.size() && i < xs.size(); ++i) {
      if (!series[k].y[i] || !std::isfinite(*series[k].y[i])) continue;
      const std::string p = Num(X(i)) + "," + Num(Y(*series[k].y[i]));
      pts += (pts.empty() ? "" : " ") + p;
      dots += "<circle cx=\"" + Num(X(i)) + "\" cy=\"" + Num(Y(*series[k].y[i])) +
              "\" r=\"3\" fill=\"" + color + "\"><title>" + Esc(series[k].name) + " " + Esc(xs[i]) +
              ": " + Num(*series[k].y[i], 1) + "</title></circle>";
    }
    s += "<polyline class=\"series\" data-series=\"" + Esc(series[k].name) +
         "\" fill=\"none\" stroke=\"" + color + "\" stroke-width=\"2\" points=\"" + pts + "\"/>" +
         dots;
    const double ly = T + 14 * double(k);
    s += "<rect x=\"" + Num(L + pw + 12) + "\" y=\"" + Num(ly) +
         "\" width=\"10\" height=\"10\" fill=\"" + color + "\"/><text x=\"" + Num(L + pw + 26) +
         "\" y=\"" + Num(ly + 9) + "\" class=\"ax\">" + Esc(series[k].name) + "</text>";
  }
  return s + "</svg></figure>\n";
}

// Grouped bars over categories; a dashed reference line at `ideal`.
std::string BarChart(const std::string& id, const std::string& title,
                     const std::vector<std::string>& xs, const std::vector<Series>& series,
                     double y_max, double ideal) {
  const double W = 520, H = 300, L = 50, R = 140, T = 30, B = 45;
  const double pw = W - L - R, ph = H - T - B;
  auto Y = [&](double v) { return T + ph * (1 - std::clamp(v / y_max, 0.0, 1.0)); };
  std::string s = "<figure class=\"plot\" id=\"" + Esc(id) +
                  "\"><svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + Num(W, 0) +
                  "\" height=\"" + Num(H, 0) + "\" role=\"img\"><title>" + Esc(title) +
                  "</title><text x=\"" + Num(L, 0) + "\" y=\"18\" class=\"pt\">" + Esc(title) +
                  "</text>";
  for (int k = 0; k <= 4; ++k) {
    const double v = y_max * k / 4, y = Y(v);
    s += "<line x1=\"" + Num(L) + "\" x2=\"" + Num(L + pw) + "\" y1=\"" + Num(y) + "\" y2=\"" +
         Num(y) + "\" class=\"grid\"/><text x=\"" + Num(L - 6) + "\" y=\"" + Num(y + 4) +
         "\" class=\"ax\" text-anchor=\"end\">" + Num(v, 2) + "</text>";
  }
  const double group_w = pw / double(xs.size());
  const double bar_w = group_w * 0.8 / double(std::max<size_t>(1, series.size()));
  for (size_t i = 0; i < xs.size(); ++i) {
    s += "<text x=\"" + Num(L + group_w * (i + 0.5)) + "\" y=\"" + Num(T + ph + 16) +
         "\" class=\"ax\" text-anchor=\"middle\">" + Esc(xs[i]) + "</text>";
  }
  for (size_t k = 0; k < series.size(); ++k) {
    const char* color = kColors[k % 8];
    s += "<g class=\"series\" data-series=\"" + Esc(series[k].name) + "\">";
    for (size_t i = 0; i < xs.size() && i < series[k].y.size(); ++i) {
      if (!series[k].y[i]) continue;
      const double v = *series[k].y[i];
      const double x = L + group_w * (i + 0.1) + bar_w * k;
      s += "<rect x=\"" + Num(x) + "\" y=\"" + Num(Y(v)) + "\" width=\"" + Num(bar_w) +
           "\" height=\"" + Num(T + ph - Y(v)) + "\" fill=\"" + color + "\"><title>" +
           Esc(series[k].name) + " " + Esc(xs[i]) + ": " + Num(v, 3) + "</title></rect>";
    }
    s += "</g>";
    const double ly = T + 14 * double(k);
    s += "<rect x=\"" + Num(L + pw + 12) + "\" y=\"" + Num(ly) +
         "\" width=\"10\" height=\"10\" fill=\"" + color + "\"/><text x=\"" + Num(L + pw + 26) +
         "\" y=\"" + Num(ly + 9) + "\" class=\"ax\">" + Esc(series[k].name) + "</text>";
  }
  s += "<line x1=\"" + Num(L) + "\" x2=\"" + Num(L + pw) + "\" y1=\"" + Num(Y(ideal)) + "\" y2=\"" +
       Num(Y(ideal)) + "\" class=\"ideal\"/><text x=\"" + Num(L + pw + 12) + "\" y=\"" +
       Num(Y(ideal) + 4) + "\" class=\"ax\">ideal " + Num(ideal, 3) + "</text>";
  return s + "</svg></figure>\n";
}

std::string Cell(double v, int decimals = 1) {
  if (!std::isfinite(v)) return "<td data-v=\"\">-</td>";
  return "<td data-v=\"" + Num(v, 6) + "\">" + Num(v, decimals) + "</td>";
}

std::string TextCell(const std::string& s) {
  return "<td data-v=\"" + Esc(s) + "\">" + Esc(s) + "</td>";
}

std::string Links(const Model& m, const Row& r) {
  return "<td><a href=\"" + Esc(m.results_href + r.entry->file.generic_string()) +
         "\">json</a> <a href=\"#cmd-" + std::to_string(r.command_index) +
         "\" class=\"repro\" title=\"" + Esc(m.commands[r.command_index]) + "\">reproduce</a></td>";
}

double CalibrationMean(const Row& r) {
  const Json& e = r.entry->result.extra;
  if (!e.contains("calibration") || !e.at("calibration").contains("within_one_sigma")) {
    return std::nan("");
  }
  double sum = 0;
  int n = 0;
  for (const auto& v : e.at("calibration").at("within_one_sigma")) {
    if (v.is_number()) sum += v.get<double>(), ++n;
  }
  return n ? sum / n : std::nan("");
}

double Spearman(const Row& r) {
  const Json& e = r.entry->result.extra;
  if (!e.contains("calibration")) return std::nan("");
  const Json& c = e.at("calibration");
  return c.contains("spearman_sigma_obs_divergence") &&
                 c.at("spearman_sigma_obs_divergence").is_number()
             ? c.at("spearman_sigma_obs_divergence").get<double>()
             : std::nan("");
}

std::string Table2d(const Model& m, const Table& t, const std::string& id) {
  std::string s = "<table class=\"lb\" id=\"" + id + "\"><thead><tr>";
  const std::vector<std::pair<const char*, const char*>> head = {
      {"method", "text"}, {"AP*", "num"},      {"AP80", "num"},      {"MR*", "num"},
      {"MR80", "num"},    {"APθ*", "num"},     {"within 1σ", "num"}, {"ρ(σ_obs, div)", "num"},
      {"GTs", "num"},     {"time (s)", "num"}, {"status", "text"},   {"", "none"}};
  for (const auto& [h, type] : head) {
    s += std::string("<th data-type=\"") + type + "\">" + h + "</th>";
  }
  s += "</tr></thead><tbody>";
  for (const Row& r : t.rows) {
    s += "<tr" + std::string(r.failed ? " class=\"failed\"" : "") + ">" + TextCell(r.method);
    for (const char* k : {"AP_star", "AP80", "MR_star", "MR80", "APtheta_star"}) {
      s += Cell(Metric(r, k));
    }
    s += Cell(CalibrationMean(r), 3) + Cell(Spearman(r), 2) + Cell(Metric(r, "gts"), 0) +
         Cell(r.seconds, 1) +
         (r.failed ? "<td data-v=\"failed\" title=\"" + Esc(r.error) + "\">failed</td>"
                   : TextCell("ok")) +
         Links(m, r) + "</tr>";
  }
  return s + "</tbody></table>\n";
}

std::string Table3d(const Model& m, const Table& t, const std::string& id) {
  std::string s = "<table class=\"lb\" id=\"" + id + "\"><thead><tr>";
  const std::vector<std::pair<const char*, const char*>> head = {
      {"method", "text"},       {"views", "text"},    {"O3D", "num"},    {"angle (deg)", "num"},
      {"position (mm)", "num"}, {"estimable", "num"}, {"failed", "num"}, {"time (s)", "num"},
      {"status", "text"},       {"", "none"}};
  for (const auto& [h, type] : head) {
    s += std::string("<th data-type=\"") + type + "\">" + h + "</th>";
  }
  s += "</tr></thead><tbody>";
  for (const Row& r : t.rows) {
    s += "<tr" + std::string(r.failed ? " class=\"failed\"" : "") + ">" + TextCell(r.method) +
         TextCell(r.views_label) + Cell(Metric(r, "O3D")) + Cell(Metric(r, "angle_deg")) +
         Cell(Metric(r, "position_mm")) + Cell(Metric(r, "estimable"), 0) +
         Cell(Metric(r, "failed"), 0) + Cell(r.seconds, 1) +
         (r.failed ? "<td data-v=\"failed\" title=\"" + Esc(r.error) + "\">failed</td>"
                   : TextCell("ok")) +
         Links(m, r) + "</tr>";
  }
  return s + "</tbody></table>\n";
}

std::vector<std::string> Methods(const Table& t) {
  std::vector<std::string> out;
  for (const Row& r : t.rows) {
    if (std::find(out.begin(), out.end(), r.method) == out.end()) out.push_back(r.method);
  }
  return out;
}

std::string Plots3d(const Table& t, const std::string& id) {
  std::string s;
  const std::vector<std::string> methods = Methods(t);
  // O3D against view ratio (descending).
  std::set<double, std::greater<>> ratios;
  std::set<int> counts;
  for (const Row& r : t.rows) {
    if (r.failed) continue;
    if (r.view_count > 0)
      counts.insert(r.view_count);
    else
      ratios.insert(r.view_ratio);
  }
  if (ratios.size() >= 2) {
    std::vector<std::string> xs;
    std::vector<double> rv(ratios.begin(), ratios.end());
    for (double q : rv) {
      for (const Row& r : t.rows) {
        if (r.view_count == 0 && r.view_ratio == q) {
          xs.push_back(r.views_label);
          break;
        }
      }
    }
    std::vector<Series> series;
    for (const std::string& me : methods) {
      Series se{me, std::vector<std::optional<double>>(rv.size())};
      for (const Row& r : t.rows) {
        if (r.method != me || r.failed || r.view_count > 0) continue;
        for (size_t i = 0; i < rv.size(); ++i)
          if (rv[i] == r.view_ratio) se.y[i] = Metric(r, "O3D");
      }
      series.push_back(se);
    }
    s += LineChart(id + "-ratio", "O3D against view ratio", "view ratio", "O3D (%)", xs, series);
  }
  if (!counts.empty()) {
    std::vector<int> kv(counts.begin(), counts.end());
    std::vector<std::string> xs;
    for (int k : kv) xs.push_back(std::to_string(k));
    const bool all = ratios.count(1.0) > 0;
    if (all) xs.push_back("all");
    if (xs.size() >= 2) {
      std::vector<Series> series;
      for (const std::string& me : methods) {
        Series se{me, std::vector<std::optional<double>>(xs.size())};
        for (const Row& r : t.rows) {
          if (r.method != me || r.failed) continue;
          for (size_t i = 0; i < kv.size(); ++i)
            if (kv[i] == r.view_count) se.y[i] = Metric(r, "O3D");
          if (all && r.view_count == 0 && r.view_ratio == 1) se.y.back() = Metric(r, "O3D");
        }
        series.push_back(se);
      }
      s += LineChart(id + "-count", "O3D against view count K", "views K", "O3D (%)", xs, series);
    }
  }
  return s;
}

std::string BinLabel(double lo, double hi) { return Num(lo, 1) + "-" + Num(hi, 1); }

std::string Plots2d(const Table& t, const std::string& id) {
  std::string s;
  // AP* against visibility bin, from each result's breakdown.
  std::vector<std::pair<double, double>> bins;
  for (const Row& r : t.rows) {
    const Json& b = r.entry->result.breakdowns;
    if (r.failed || !b.contains("visibility")) continue;
    for (const Json& e : b.at("visibility")) {
      const std::pair<double, double> bin = {e.at("range")[0].get<double>(),
                                             e.at("range")[1].get<double>()};
      if (std::find(bins.begin(), bins.end(), bin) == bins.end()) bins.push_back(bin);
    }
  }
  std::sort(bins.begin(), bins.end());
  if (bins.size() >= 2) {
    std::vector<std::string> xs;
    for (const auto& b : bins) xs.push_back(BinLabel(b.first, b.second));
    std::vector<Series> series;
    for (const Row& r : t.rows) {
      const Json& b = r.entry->result.breakdowns;
      if (r.failed || !b.contains("visibility")) continue;
      Series se{r.method, std::vector<std::optional<double>>(bins.size())};
      for (const Json& e : b.at("visibility")) {
        const std::pair<double, double> bin = {e.at("range")[0].get<double>(),
                                               e.at("range")[1].get<double>()};
        const size_t i = std::find(bins.begin(), bins.end(), bin) - bins.begin();
        if (e.contains("AP_star") && e.at("AP_star").is_number())
          se.y[i] = e.at("AP_star").get<double>();
      }
      series.push_back(se);
    }
    s += LineChart(id + "-vis", "AP* against visibility", "visib_fract bin", "AP* (%)", xs, series);
  }
  // Calibration: share of offsets within one predicted sigma.
  const std::vector<std::string> offsets = {"dx", "dy", "da", "db", "dtheta", "ds"};
  std::vector<Series> cal;
  for (const Row& r : t.rows) {
    const Json& e = r.entry->result.extra;
    if (r.failed || !e.contains("calibration") ||
        !e.at("calibration").contains("within_one_sigma")) {
      continue;
    }
    Series se{r.method, {}};
    for (const std::string& o : offsets) {
      const Json& w = e.at("calibration").at("within_one_sigma");
      se.y.push_back(w.contains(o) && w.at(o).is_number()
                         ? std::optional<double>(w.at(o).get<double>())
                         : std::nullopt);
    }
    cal.push_back(se);
  }
  if (!cal.empty()) {
    s += BarChart(id + "-cal", "Calibration: share of offset errors within 1 predicted sigma",
                  offsets, cal, 1.0, 0.6827);
  }
  return s;
}

// Across the datasets of one sweep group made in visibility bins: AP* per
// detector and O3D (all views) per estimator against the bin.
std::string VisibilityGroupPlots(const Model& m) {
  std::string s;
  std::map<std::string, std::vector<const Table*>> groups;
  for (const Table& t : m.tables) {
    if (t.visibility_bin && !t.dataset_group.empty()) groups[t.dataset_group].push_back(&t);
  }
  int n = 0;
  for (const auto& [group, tables] : groups) {
    for (const char* task : {"detection2d", "estimation3d"}) {
      std::vector<std::pair<double, double>> bins;
      std::vector<std::string> methods;
      for (const Table* t : tables) {
        if (t->task != task) continue;
        bins.push_back(*t->visibility_bin);
        for (const std::string& me : Methods(*t))
          if (std::find(methods.begin(), methods.end(), me) == methods.end()) methods.push_back(me);
      }
      std::sort(bins.begin(), bins.end());
      bins.erase(std::unique(bins.begin(), bins.end()), bins.end());
      if (bins.size() < 2) continue;
      std::vector<std::string> xs;
      for (const auto& b : bins) xs.push_back(BinLabel(b.first, b.second));
      std::vector<Series> series;
      const bool is2d = std::string(task) == "detection2d";
      for (const std::string& me : methods) {
        Series se{me, std::vector<std::optional<double>>(bins.size())};
        for (const Table* t : tables) {
          if (t->task != task) continue;
          const size_t i = std::find(bins.begin(), bins.end(), *t->visibility_bin) - bins.begin();
          for (const Row& r : t->rows) {
            if (r.method != me || r.failed) continue;
            if (!is2d && !(r.view_count == 0 && r.view_ratio == 1)) continue;
            se.y[i] = Metric(r, is2d ? "AP_star" : "O3D");
          }
        }
        series.push_back(se);
      }
      s += "<h3>" + Esc(group) + ": " + (is2d ? "AP*" : "O3D") +
           " against the dataset's visibility bin</h3>\n" +
           LineChart("group-" + std::to_string(n++),
                     std::string(is2d ? "AP*" : "O3D (all views)") + " against visibility bin",
                     "dataset visibility bin", is2d ? "AP* (%)" : "O3D (%)", xs, series);
    }
  }
  return s;
}

const char kStyle[] = R"(
body{font-family:system-ui,sans-serif;margin:2em;color:#222;max-width:1200px}
h1{font-size:1.6em}h2{margin-top:2em;border-bottom:1px solid #ccc}
table.lb{border-collapse:collapse;margin:1em 0;font-size:0.92em}
table.lb th,table.lb td{padding:3px 9px;border-bottom:1px solid #e4e4e4;text-align:right}
table.lb td:first-child,table.lb th:first-child{text-align:left}
table.lb th{cursor:pointer;background:#f4f4f4;user-select:none}
table.lb th.asc::after{content:" \25B2"}table.lb th.desc::after{content:" \25BC"}
tr.failed td{color:#b00}
figure.plot{display:inline-block;margin:0.5em 1em 0.5em 0}
.pt{font-size:13px;font-weight:600}.ax{font-size:11px;fill:#444}
.grid{stroke:#e6e6e6}.ideal{stroke:#555;stroke-dasharray:4 3}
pre{background:#f6f6f6;padding:6px;white-space:pre-wrap;word-break:break-all}
)";

// Sorting: numbers by value (empty last), text by locale order; a second
// click reverses. "#sort=ID:COL[:desc]" clicks that header on load.
const char kScript[] = R"(
function sortTable(th){
  var table=th.closest('table'),tbody=table.tBodies[0];
  var col=Array.prototype.indexOf.call(th.parentNode.children,th);
  var num=th.dataset.type==='num';
  var desc=th.classList.contains('asc');
  Array.prototype.forEach.call(th.parentNode.children,function(h){h.classList.remove('asc','desc');});
  th.classList.add(desc?'desc':'asc');
  var rows=Array.prototype.slice.call(tbody.rows);
  rows.sort(function(a,b){
    var x=a.cells[col].dataset.v,y=b.cells[col].dataset.v;
    if(num){
      if(x===''&&y==='')return 0;if(x==='')return 1;if(y==='')return -1;
      var d=parseFloat(x)-parseFloat(y);return desc?-d:d;}
    var c=x.localeCompare(y);return desc?-c:c;});
  rows.forEach(function(r){tbody.appendChild(r);});
}
document.querySelectorAll('table.lb th').forEach(function(th){
  if(th.dataset.type!=='none')th.addEventListener('click',function(){sortTable(th);});});
(function(){
  var m=/#sort=([^:]+):(\d+)(:desc)?/.exec(location.hash);if(!m)return;
  var t=document.getElementById(m[1]);if(!t)return;
  var th=t.tHead.rows[0].cells[parseInt(m[2],10)];if(!th)return;
  th.click();if(m[3])th.click();
})();
)";

}  // namespace

std::string RenderHtml(const Model& m) {
  std::string body;
  int k = 0;
  int results = 0;
  for (const Table& t : m.tables) {
    const std::string id = "t" + std::to_string(k++);
    results += static_cast<int>(t.rows.size());
    const bool is2d = t.task == "detection2d";
    body += "<section class=\"task\" data-task=\"" + t.task + "\" data-dataset=\"" +
            Esc(t.dataset_hash) + "\"><h2>" + (is2d ? "2D detection" : "3D estimation") + ": " +
            Esc(t.title) + "</h2>\n<p class=\"hash\">dataset sha256 " +
            Esc(t.dataset_hash.empty() ? "(not made)" : t.dataset_hash) + "</p>\n";
    body += is2d ? Table2d(m, t, id) : Table3d(m, t, id);
    body += is2d ? Plots2d(t, id) : Plots3d(t, id);
    body += "</section>\n";
  }
  const std::string group_plots = VisibilityGroupPlots(m);
  if (!group_plots.empty())
    body += "<section><h2>Across visibility bins</h2>\n" + group_plots + "</section>\n";
  body += "<section id=\"commands\"><h2>Reproduce</h2>\n";
  for (size_t i = 0; i < m.commands.size(); ++i) {
    body += "<pre id=\"cmd-" + std::to_string(i) + "\">" + Esc(m.commands[i]) + "</pre>\n";
  }
  body += "</section>\n";
  return "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
         "<title>occbench leaderboard</title><style>" +
         std::string(kStyle) + "</style></head><body>\n<h1>occbench leaderboard</h1>\n<p>" +
         std::to_string(results) + " results in " + std::to_string(m.tables.size()) +
         " tables; click a column header to sort. Results of different datasets (sha256 of "
         "MANIFEST.sha256) are never mixed in one table.</p>\n" +
         body + "<script>" + kScript + "</script>\n</body></html>\n";
}

}  // namespace occ::lb
