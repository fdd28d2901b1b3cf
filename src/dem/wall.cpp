#include "dem/wall.hpp"

namespace gh::dem {

std::vector<Wall> box_walls(const Box& box, const WallMaterial& material) {
  std::vector<Wall> walls;
  for (int axis = 0; axis < 3; ++axis)
    for (int high = 0; high < 2; ++high) {
      Wall w;
      w.axis = axis;
      w.side = high ? -1 : +1;
      w.position = high ? box.hi[axis] : box.lo[axis];
      w.material = material;
      walls.push_back(w);
    }
  return walls;
}

}  // namespace gh::dem
