# Geometry of the search grid. Cells are row-major (index = y * width + x),
# x east, y north; cell (0, 0) spans [0, cell_size)^2 in the map frame.
int32 width         # [cells] along x (east)
int32 height        # [cells] along y (north)
float64 cell_size   # [m] side of one square cell
