# Makes tests/data/yade/settle_{a,b}.txt with YADE (Debian's yade 2023.02a): about 200 spheres
# settling under gravity in a closed box of facets, exported by yade.export.text after 3000 steps
# and 300 steps later. Run from the repository root: yade -n -x tests/data/yade/settle.py
from yade import export, geom, pack

O.materials.append(FrictMat(young=1e7, poisson=0.3, frictionAngle=0.5, density=2550))
O.bodies.append(geom.facetBox((0.01, 0.015, 0.01), (0.01, 0.015, 0.01), wallMask=63))
sp = pack.SpherePack()
sp.makeCloud((0, 0, 0), (0.02, 0.03, 0.02), rMean=0.0012, rRelFuzz=0.3, num=200, seed=1)
sp.toSimulation()
O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Facet_Aabb()]),
    InteractionLoop([Ig2_Sphere_Sphere_ScGeom(), Ig2_Facet_Sphere_ScGeom()], [Ip2_FrictMat_FrictMat_FrictPhys()],
                    [Law2_ScGeom_FrictPhys_CundallStrack()]),
    NewtonIntegrator(gravity=(0, -9.81, 0), damping=0.4),
]
O.dt = 0.5 * PWaveTimeStep()
O.run(3000, True)
export.text('tests/data/yade/settle_a.txt')
O.run(300, True)
export.text('tests/data/yade/settle_b.txt')
