// A downstream program: finds sfrcdem with find_package and uses the public headers.
#include <cstdio>

#include <sfrcdem/sfrcdem.hpp>

int main() {
  const sfrcdem::contact::ContactGeometry g;
  std::printf("sfrcdem %s, wall contact: %d\n", sfrcdem::version_string, g.is_wall() ? 1 : 0);
  return g.is_wall() ? 0 : 1;
}
