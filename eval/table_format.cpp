// The table's formats: Markdown, CSV, LaTeX (booktabs), JSON and HTML.
#include <algorithm>

#include "eval/table.h"

namespace ratvision::eval {
namespace {

constexpr const char* kMissingMarkdown = "–";  // en dash
constexpr const char* kMissingLatex = "--";    // LaTeX's en dash

// Characters, not bytes, of UTF-8 text (for padding).
size_t width(const std::string& s) {
  return static_cast<size_t>(std::count_if(s.begin(), s.end(), [](char c) { return (c & 0xC0) != 0x80; }));
}

// Whether row r's first key repeats the row above: left blank in Markdown
// and LaTeX when there are several key columns (the paper's grouping).
bool repeatsGroup(const Table& t, size_t r) {
  return t.key_columns >= 2 && r > 0 && t.rows[r][0].present == t.rows[r - 1][0].present &&
         t.rows[r][0].text == t.rows[r - 1][0].text;
}

std::string replaceAll(std::string s, const std::string& from, const std::string& to) {
  for (size_t at = 0; (at = s.find(from, at)) != std::string::npos; at += to.size()) s.replace(at, from.size(), to);
  return s;
}

}  // namespace

std::string formatMarkdown(const Table& t) {
  const size_t n = t.columns.size();
  std::vector<std::vector<std::string>> cells(t.rows.size() + 1, std::vector<std::string>(n));
  for (size_t c = 0; c < n; ++c) cells[0][c] = replaceAll(t.columns[c].header, "|", "\\|");
  for (size_t r = 0; r < t.rows.size(); ++r) {
    for (size_t c = 0; c < n; ++c) {
      const TableCell& cell = t.rows[r][c];
      std::string s = !cell.present ? kMissingMarkdown : replaceAll(cell.text, "|", "\\|");
      if (cell.present && t.columns[c].percent) s += "%";
      if (cell.best) s = "**" + s + "**";
      if (c == 0 && repeatsGroup(t, r)) s.clear();
      cells[r + 1][c] = s;
    }
  }
  std::vector<size_t> w(n, 3);
  for (const auto& row : cells)
    for (size_t c = 0; c < n; ++c) w[c] = std::max(w[c], width(row[c]));
  const auto line = [&](const std::vector<std::string>& row) {
    std::string out = "|";
    for (size_t c = 0; c < n; ++c) {
      const std::string pad(w[c] - width(row[c]), ' ');
      out += ' ';
      out += t.columns[c].metric ? pad + row[c] : row[c] + pad;
      out += " |";
    }
    return out + "\n";
  };
  std::string out = line(cells[0]) + "|";
  for (size_t c = 0; c < n; ++c) {
    const std::string dashes(w[c] + 1, '-');
    out += t.columns[c].metric ? dashes + ":|" : ':' + dashes + '|';
  }
  out += "\n";
  for (size_t r = 1; r < cells.size(); ++r) out += line(cells[r]);
  return out;
}

std::string formatCsv(const Table& t) {
  const auto field = [](const std::string& s) {
    if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
    return '"' + replaceAll(s, "\"", "\"\"") + '"';
  };
  std::string out;
  for (size_t c = 0; c < t.columns.size(); ++c) {
    if (c) out += ',';
    out += field(t.columns[c].header);
  }
  out += "\n";
  for (const auto& row : t.rows) {
    for (size_t c = 0; c < row.size(); ++c) {
      if (c) out += ',';
      if (row[c].present) out += field(row[c].text);
    }
    out += "\n";
  }
  return out;
}

std::string latexEscape(const std::string& text) {
  std::string out;
  for (char ch : text) {
    switch (ch) {
      case '\\': out += "\\textbackslash{}"; break;
      case '~': out += "\\textasciitilde{}"; break;
      case '^': out += "\\textasciicircum{}"; break;
      case '&': case '%': case '$': case '#': case '_': case '{': case '}':
        out += '\\';
        out += ch;
        break;
      default: out += ch;
    }
  }
  return out;
}

std::string formatLatex(const Table& t) {
  std::string spec;
  for (const auto& c : t.columns) spec += c.metric ? 'r' : 'l';
  std::string out = "\\begin{tabular}{" + spec + "}\n\\toprule\n";
  for (size_t c = 0; c < t.columns.size(); ++c) {
    if (c) out += " & ";
    out += latexEscape(t.columns[c].header);
  }
  out += " \\\\\n\\midrule\n";
  for (size_t r = 0; r < t.rows.size(); ++r) {
    if (t.key_columns >= 2 && r > 0 && !repeatsGroup(t, r)) out += "\\midrule\n";
    for (size_t c = 0; c < t.columns.size(); ++c) {
      const TableCell& cell = t.rows[r][c];
      std::string s = !cell.present ? kMissingLatex : latexEscape(cell.text);
      if (cell.present && t.columns[c].percent) s += "\\%";
      if (cell.best) s = "\\textbf{" + s + "}";
      if (c == 0 && repeatsGroup(t, r)) s.clear();
      if (c) out += " & ";
      out += s;
    }
    out += " \\\\\n";
  }
  return out + "\\bottomrule\n\\end{tabular}\n";
}

std::string formatJson(const Table& t) {
  Json columns = Json::array();
  for (const auto& c : t.columns) columns.push_back(c.header);
  // One line per row, so that the file reads like the table.
  std::string rows, best;
  for (size_t r = 0; r < t.rows.size(); ++r) {
    Json cells = Json::array(), marks = Json::array();
    for (size_t c = 0; c < t.columns.size(); ++c) {
      const TableCell& cell = t.rows[r][c];
      if (!cell.present) cells.push_back(nullptr);
      else if (!t.columns[c].metric) cells.push_back(cell.text);
      else if (t.columns[c].integer) cells.push_back(static_cast<long long>(cell.number));
      else cells.push_back(cell.number);
      marks.push_back(cell.best);
    }
    const char* sep = r + 1 < t.rows.size() ? ",\n" : "\n";
    rows += "    " + cells.dump() + sep;
    best += "    " + marks.dump() + sep;
  }
  return "{\n  \"columns\": " + columns.dump() + ",\n  \"rows\": [\n" + rows + "  ],\n  \"best\": [\n" + best +
         "  ]\n}\n";
}

std::string htmlEscape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char ch : text) {
    switch (ch) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += ch;
    }
  }
  return out;
}

std::string formatHtml(const Table& t) {
  const auto open = [&](const char* tag, size_t c) {
    return std::string("<") + tag + (t.columns[c].metric ? " class=\"num\">" : ">");
  };
  std::string out = "<table>\n<thead><tr>";
  for (size_t c = 0; c < t.columns.size(); ++c) out += open("th", c) + htmlEscape(t.columns[c].header) + "</th>";
  out += "</tr></thead>\n<tbody>\n";
  for (size_t r = 0; r < t.rows.size(); ++r) {
    out += "<tr>";
    for (size_t c = 0; c < t.columns.size(); ++c) {
      const TableCell& cell = t.rows[r][c];
      std::string s = !cell.present ? kMissingMarkdown : htmlEscape(cell.text);
      if (cell.present && t.columns[c].percent) s += "%";
      if (cell.best) s = "<strong>" + s + "</strong>";
      if (c == 0 && repeatsGroup(t, r)) s.clear();
      out += open("td", c) + s + "</td>";
    }
    out += "</tr>\n";
  }
  return out + "</tbody>\n</table>\n";
}

}  // namespace ratvision::eval
