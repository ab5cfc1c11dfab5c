// check_png FILE WIDTH HEIGHT: the PNG exists, is WIDTH x HEIGHT and is not blank (at least
// 16 distinct colours, and no single colour covers more than 95 % of the pixels; the window's
// controls alone pass, an empty or one-colour window does not).
#include <stb_image.h>

#include <cstdio>
#include <cstdlib>
#include <map>

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: check_png FILE WIDTH HEIGHT\n");
    return 2;
  }
  int w = 0, h = 0, c = 0;
  unsigned char* px = stbi_load(argv[1], &w, &h, &c, 3);
  if (!px) {
    std::fprintf(stderr, "%s: cannot read as PNG\n", argv[1]);
    return 1;
  }
  const int want_w = std::atoi(argv[2]), want_h = std::atoi(argv[3]);
  // colour histogram
  std::map<unsigned, long> counts;
  const long n = long(w) * h;
  for (long i = 0; i < n; ++i) ++counts[(unsigned(px[3 * i]) << 16) | (unsigned(px[3 * i + 1]) << 8) | px[3 * i + 2]];
  stbi_image_free(px);
  long top = 0;
  for (const auto& [col, k] : counts) top = k > top ? k : top;
  std::printf("%s: %dx%d, %zu colours, most common covers %.1f %%\n", argv[1], w, h, counts.size(), 100.0 * double(top) / double(n));
  if (w != want_w || h != want_h) {
    std::fprintf(stderr, "size %dx%d, expected %dx%d\n", w, h, want_w, want_h);
    return 1;
  }
  if (counts.size() < 16 || double(top) > 0.95 * double(n)) {
    std::fprintf(stderr, "blank: too few colours or one colour almost everywhere\n");
    return 1;
  }
  return 0;
}
