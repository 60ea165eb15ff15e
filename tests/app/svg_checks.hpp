#pragma once
// Checks on a rendered SVG, shared by the svg and plots tests.

#include <algorithm>
#include <cstdlib>
#include <string>
#include <utility>
#include <vector>

#include "sfd_app/svg.hpp"

namespace svg_checks {

/// Well-formedness as an XML parser sees it: every element closed in order,
/// attributes quoted, nothing after the root. Returns "" or what is wrong.
inline std::string xml_problem(const std::string& doc) {
  std::vector<std::string> stack;
  std::size_t i = doc.find("<svg");
  if (doc.rfind("<?xml", 0) != 0 || i == std::string::npos) return "no XML declaration or no <svg> root";
  while ((i = doc.find('<', i)) != std::string::npos) {
    const std::size_t j = doc.find('>', i);
    if (j == std::string::npos) return "unterminated tag";
    const std::string tag = doc.substr(i + 1, j - i - 1);
    if (tag.find('<') != std::string::npos) return "'<' inside a tag";
    if (std::count(tag.begin(), tag.end(), '"') % 2) return "unbalanced quotes in <" + tag + ">";
    if (tag[0] == '/') {
      if (stack.empty() || stack.back() != tag.substr(1)) return "unexpected </" + tag.substr(1) + ">";
      stack.pop_back();
    } else if (tag.back() != '/') {
      stack.push_back(tag.substr(0, tag.find_first_of(" \n")));
    }
    i = j + 1;
    if (stack.empty()) return doc.find('<', i) == std::string::npos ? "" : "content after the root element";
  }
  return stack.empty() ? "" : "unclosed <" + stack.back() + ">";
}

inline std::size_t count(const std::string& doc, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = doc.find(what); at != std::string::npos; at = doc.find(what, at + 1)) ++n;
  return n;
}

/// The (x, y) points of every polyline, in order.
inline std::vector<std::vector<std::pair<double, double>>> polyline_points(const std::string& doc) {
  std::vector<std::vector<std::pair<double, double>>> out;
  for (std::size_t at = doc.find("<polyline"); at != std::string::npos; at = doc.find("<polyline", at + 1)) {
    const auto p = doc.find("points=\"", at) + 8;
    const auto end = doc.find('"', p);
    std::vector<std::pair<double, double>> pts;
    const char* c = doc.c_str() + p;
    while (c < doc.c_str() + end) {
      char* next = nullptr;
      const double x = std::strtod(c, &next);
      if (next == c) break;
      const double y = std::strtod(next + 1, &next);
      pts.push_back({x, y});
      c = next;
      while (*c == ' ') ++c;
    }
    out.push_back(pts);
  }
  return out;
}

/// "" if no two text boxes intersect and every <text> has its box, else the first pair.
inline std::string overlapping_text(const sfd::app::RenderedFigure& r) {
  if (count(r.svg, "<text") != r.text.size())
    return std::to_string(count(r.svg, "<text")) + " texts drawn, " + std::to_string(r.text.size()) + " boxes known";
  for (std::size_t i = 0; i < r.text.size(); ++i)
    for (std::size_t j = i + 1; j < r.text.size(); ++j)
      if (r.text[i].intersects(r.text[j])) return "'" + r.text[i].text + "' overlaps '" + r.text[j].text + "'";
  return "";
}

/// "" if every text box lies on the canvas.
inline std::string text_outside(const sfd::app::RenderedFigure& r) {
  for (const auto& b : r.text)
    if (b.x0 < 0 || b.y0 < 0 || b.x1 > r.width || b.y1 > r.height) return "'" + b.text + "' leaves the canvas";
  return "";
}

}  // namespace svg_checks
