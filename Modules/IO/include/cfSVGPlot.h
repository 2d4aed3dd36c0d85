#ifndef cfSVGPlot_h
#define cfSVGPlot_h
// A minimal SVG chart writer (line series and bars with axes, ticks and a legend) for figures and plots a program
// writes itself, so neither a report nor a CLI needs a plotting package or an X server: the phantom study's figures,
// ExploreShapeModel's explained-variance plot.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace cf
{
/** \class SVGPlot
 * \brief An SVG chart of line and bar series. \ingroup CranioFaceIO */
class SVGPlot
{
public:
  struct Series
  {
    std::string         Name;
    std::vector<double> X, Y;
    std::string         Colour{ "#1f77b4" };
    bool                Bars{ false };
    bool                Dashed{ false };
  };

  SVGPlot(std::string title, std::string xLabel, std::string yLabel)
    : m_Title(std::move(title))
    , m_XLabel(std::move(xLabel))
    , m_YLabel(std::move(yLabel))
  {}

  void
  Add(Series s)
  {
    m_Series.push_back(std::move(s));
  }

  /** Writes the chart; throws std::runtime_error when the file cannot be written. */
  void
  Write(const std::string & path) const
  {
    double x0 = 1e300, x1 = -1e300, y1 = 0.0;
    for (const auto & s : m_Series)
    {
      for (size_t i = 0; i < s.X.size(); ++i)
      {
        x0 = std::min(x0, s.X[i] - (s.Bars ? 0.5 : 0.0));
        x1 = std::max(x1, s.X[i] + (s.Bars ? 0.5 : 0.0));
        y1 = std::max(y1, s.Y[i]);
      }
    }
    if (!(x1 > x0))
    {
      x1 = x0 + 1.0;
    }
    const double ystep = NiceStep(y1 / 5.0);
    y1 = std::ceil(y1 / ystep + 1e-9) * ystep;
    if (y1 <= 0)
    {
      y1 = 1.0;
    }
    const double       W = 640, H = 400, L = 70, R = 20, T = 40, B = 60;
    auto               px = [&](double x) { return L + (x - x0) / (x1 - x0) * (W - L - R); };
    auto               py = [&](double y) { return H - B - y / y1 * (H - T - B); };
    std::ostringstream o;
    o << std::fixed << std::setprecision(1);
    o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H
      << "\" font-family=\"sans-serif\" font-size=\"13\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
    o << "<text x=\"" << W / 2 << "\" y=\"22\" text-anchor=\"middle\" font-size=\"15\">" << Escape(m_Title)
      << "</text>\n";
    for (double y = 0; y <= y1 + 1e-9; y += ystep)
    {
      o << "<line x1=\"" << L << "\" x2=\"" << W - R << "\" y1=\"" << py(y) << "\" y2=\"" << py(y)
        << "\" stroke=\"#ddd\"/><text x=\"" << L - 6 << "\" y=\"" << py(y) + 4 << "\" text-anchor=\"end\">" << Format(y)
        << "</text>\n";
    }
    const double xstep = NiceStep((x1 - x0) / 8.0);
    for (double x = std::ceil(x0 / xstep) * xstep; x <= x1 + 1e-9; x += xstep)
    {
      o << "<text x=\"" << px(x) << "\" y=\"" << H - B + 18 << "\" text-anchor=\"middle\">" << Format(x) << "</text>\n";
    }
    o << "<line x1=\"" << L << "\" x2=\"" << W - R << "\" y1=\"" << H - B << "\" y2=\"" << H - B
      << "\" stroke=\"black\"/>\n<line x1=\"" << L << "\" x2=\"" << L << "\" y1=\"" << T << "\" y2=\"" << H - B
      << "\" stroke=\"black\"/>\n";
    o << "<text x=\"" << (L + W - R) / 2 << "\" y=\"" << H - 18 << "\" text-anchor=\"middle\">" << Escape(m_XLabel)
      << "</text>\n<text transform=\"translate(18," << (T + H - B) / 2 << ") rotate(-90)\" text-anchor=\"middle\">"
      << Escape(m_YLabel) << "</text>\n";
    const size_t bars =
      static_cast<size_t>(std::count_if(m_Series.begin(), m_Series.end(), [](const Series & s) { return s.Bars; }));
    size_t bar = 0;
    for (size_t k = 0; k < m_Series.size(); ++k)
    {
      const auto & s = m_Series[k];
      if (s.Bars)
      {
        const double w = (px(1) - px(0)) * 0.8 / static_cast<double>(std::max<size_t>(1, bars));
        for (size_t i = 0; i < s.X.size(); ++i)
        {
          const double left = px(s.X[i]) - 0.4 * (px(1) - px(0)) + static_cast<double>(bar) * w;
          o << "<rect x=\"" << left << "\" y=\"" << py(s.Y[i]) << "\" width=\"" << w << "\" height=\""
            << py(0) - py(s.Y[i]) << "\" fill=\"" << s.Colour << "\"/>\n";
        }
        ++bar;
      }
      else
      {
        o << "<polyline fill=\"none\" stroke=\"" << s.Colour << "\" stroke-width=\"2\""
          << (s.Dashed ? " stroke-dasharray=\"6,4\"" : "") << " points=\"";
        for (size_t i = 0; i < s.X.size(); ++i)
        {
          o << px(s.X[i]) << "," << py(s.Y[i]) << " ";
        }
        o << "\"/>\n";
      }
      const double ly = T + 8 + 18.0 * static_cast<double>(k);
      o << "<rect x=\"" << W - R - 200 << "\" y=\"" << ly - 9 << "\" width=\"14\" height=\"10\" fill=\"" << s.Colour
        << "\"/><text x=\"" << W - R - 180 << "\" y=\"" << ly << "\">" << Escape(s.Name) << "</text>\n";
    }
    o << "</svg>\n";
    const std::string tmp = path + ".partial";
    {
      std::ofstream f(tmp);
      f << o.str();
      if (!f)
      {
        throw std::runtime_error(path + ": cannot write");
      }
    }
    if (std::rename(tmp.c_str(), path.c_str()) != 0)
    {
      throw std::runtime_error(path + ": cannot write");
    }
  }

private:
  /** Text as SVG character data (a file name may hold '&' or '<'). */
  static std::string
  Escape(const std::string & text)
  {
    std::string out;
    for (const char c : text)
    {
      out += c == '&'   ? std::string("&amp;")
             : c == '<' ? std::string("&lt;")
             : c == '>' ? std::string("&gt;")
                        : std::string(1, c);
    }
    return out;
  }
  static double
  NiceStep(double raw)
  {
    if (!(raw > 0))
    {
      return 1.0;
    }
    const double p = std::pow(10.0, std::floor(std::log10(raw)));
    const double f = raw / p;
    return (f < 1.5 ? 1 : f < 3 ? 2 : f < 7 ? 5 : 10) * p;
  }
  static std::string
  Format(double v)
  {
    std::ostringstream s;
    s << std::setprecision(3) << (std::abs(v) < 1e-12 ? 0.0 : v);
    return s.str();
  }

  std::string         m_Title, m_XLabel, m_YLabel;
  std::vector<Series> m_Series;
};
} // namespace cf

#endif
