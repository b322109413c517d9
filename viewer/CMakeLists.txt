# Off-screen renders (VTK), interactive view, PLY/PCD export (PCL): the only layer with VTK/PCL.
