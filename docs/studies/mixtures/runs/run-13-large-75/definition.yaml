# Resolved configuration: every key with the value in force.
# Keys commented out do not apply under the choices made; they show defaults.
run:
  name: strea1-run-13                                                                                          # Run name; the default run directory is runs/<name> (so one plain folder name: no '/', not empty, not '.' or '..')
  end_time: 6                                                                                                  # [s] Simulated time at which the run ends; (0, 1000000]
  coupling_dt: 0.001                                                                                           # [s] Coupling time step (one exchange per step); (0, 1000000]
  output_interval: 0.01                                                                                        # [s] Simulated time between particle output frames (0: every coupling step); [0, 1000000]
  endpoint: auto                                                                                               # Coupler endpoint nodes connect to: auto (a private ipc socket), tcp://HOST:PORT or ipc://PATH
  hostfile: ""                                                                                                 # With dem.ranks or cfd.ranks > 1: an Open MPI hostfile (one host a line, `HOST slots=N`) that `wurster run` passes to mpirun (--hostfile), so the DEM's or the gas's ranks run on those hosts; the coupler's run.endpoint must then be tcp:// reachable from them. Empty: all ranks on this host (README, cluster hosts)
  insecure_tcp: false                                                                                          # Allow a tcp:// run.endpoint without keys: no authentication and no encryption, anyone who reaches the port can join or stop the run. false: over tcp every process holds a CURVE key of the run (`wurster run` makes them itself; for processes started by hand `wurster keys DIR` writes them)
  max_message_size: 256                                                                                        # [MB] Largest message part (one array) the coupler accepts from a peer; a peer that sends a larger one is disconnected before its bytes are stored. The largest array is 3 values of 8 bytes per particle or cell: 256 MB holds 10.6 million particles (the upper limit is the protocol's 1e8 particles); [1, 2400]
  heartbeat_interval: 0.2                                                                                      # [s] Interval between heartbeats of each process; [0.001, 10]
  heartbeat_timeout: 2                                                                                         # [s] Silence after which a process counts as crashed or hung; [0.01, 600]
  shared_memory: true                                                                                          # Large arrays between processes on one host go through shared memory (the socket carries headers; falls back to the socket by itself where a peer cannot map it); false: everything through the socket
  strict_balances: false                                                                                       # With drying: a solvent or energy balance that does not close to run.balance_tolerance at an output frame stops the run with an error naming the balance and the frame (false: a warning in run.log; the test suite runs with true)
  balance_tolerance: 1e-06                                                                                     # Largest residual of a balance, relative to what has passed through it so far (the exchange is conservative by construction, so residuals are round-off: ~1e-10 of the throughput after 1e6 steps; docs/models/balances.md); [1e-15, 1]
  connect_timeout: 30                                                                                          # [s] Time the coupler waits for every enabled node to say hello; [0.1, 3600]
  checkpoint_interval: 0.1                                                                                     # [s] Simulated time between checkpoints (every process saves its state; `wurster run --restart` continues from the latest); 0: no checkpoints; [0, 1000000]
  checkpoint_keep: 2                                                                                           # Complete checkpoints kept in <run dir>/checkpoints (older ones are removed); >= 1
  description: "STREA-1 run 13: gap 15 mm, 50 g of 1749 um + 150 g of 2665 um, tube 150 mm, 80.3 / 4.32 m3/h"  # Free text: what the run is, e.g. the source row of a preset
  output:
    fields: "gas.velocity, gas.gas_fraction"  # Optional arrays written to particles.h5 and gas.h5: all, or a comma-separated list of particles.temperature, particles.liquid_mass, particles.coating_mass, particles.film_thickness, gas.velocity, gas.pressure_gradient, gas.gas_fraction, gas.temperature, gas.vapour_fraction (particles.* exist with drying on). Particle id, position, velocity (unless run.output.particle_velocity is false), diameter, the frame tables and gas.h5's blocked mask are always written. The run.output keys apply to coupled runs (wurster run), not to the nodes' --standalone modes
    precision: single                         # Float arrays of particles.h5 and gas.h5 (not the frame times): double = 64-bit, exact; single = 32-bit IEEE, about 7 significant digits, half the size; one of: double, single
    compression: 1                            # gzip (deflate, after byte shuffle) level of the per-particle and field datasets: 1 fastest to 9 smallest; 0: none. Lossless; costs output time per frame; [0, 9]
    particle_velocity: false                  # Write the particle velocities to particles.h5 (false: no /particles/velocity; wurster-analyze uses them only for its velocity map, so a study that needs no map saves about half of particles.h5 in single precision)
    gas_interval: 0.1                         # [s] Simulated time between gas.h5 frames: a gas frame is written with the first particle frame at or after each multiple of it (so a multiple of run.output_interval spaces them evenly); 0: with every particle frame. The analysis reads only particles.h5, so a study can keep the gas at a coarser interval (docs/output.md, output size). Not shorter than run.output_interval; [0, 1000000]
  scheme: sequential                                                                                           # Coupling scheme: sequential = DEM, then CFD on the new particles, then drying; parallel = DEM and CFD at the same time on the previous step's exchange; one of: sequential, parallel
gas:
  density: 1.2041       # [kg/m3] Gas density (air at 20 degC, 1 atm); (0, 25000]
  viscosity: 1.813e-05  # [Pa s] Gas dynamic viscosity (air, Sutherland, 20 degC); (0, 1]
  conductivity: 0.0257  # [W/(m K)] Gas thermal conductivity (air, 20 degC); (0, 1000]
  heat_capacity: 1007   # [J/(kg K)] Gas specific heat capacity (air); (0, 20000]
gravity: [0, 0, -9.81]  # [m/s2] Gravitational acceleration; [-1000, 1000]
grid:
  lower: [-0.125, -0.125, 0]  # [m] Lower corner of the coupling grid; [-100, 100]
  upper: [0.125, 0.125, 0.4]  # [m] Upper corner of the coupling grid; [-100, 100]
  cells: [32, 32, 51]         # Coupling-grid cells in x, y, z; >= 1
dem:
  substeps: 71         # DEM time steps per coupling step (dt_dem = coupling_dt / substeps); [1, 10000000]
  insertion:
    model: bed_file      # How the initial particles are placed: lattice = a regular block of dem.particle.diameter; fill = random non-overlapping placement in a region of a target mass or count, diameters from dem.insertion.size; bed_file = a saved bed (dem_state.h5, or the last frame of a particles.h5); one of: lattice, fill, bed_file
    # seed: 1            # Seed of the insertion's random numbers (std::mt19937_64): the same seed gives bitwise the same bed; >= 0; when dem.insertion.model = fill
    # fill:
      # region: box          # Region filled: box = dem.insertion.fill.box.lower/upper; vessel = the inside of the geometry.vessel between dem.insertion.fill.vessel.z_min and z_max; one of: box, vessel; when dem.insertion.model = fill
      # box:
        # lower: [-0.01, -0.01, 0]   # [m] Lower corner of the fill box (particles lie wholly inside); [-100, 100]; when dem.insertion.fill.region = box
        # upper: [0.01, 0.01, 0.02]  # [m] Upper corner of the fill box; [-100, 100]; when dem.insertion.fill.region = box
      # vessel:
        # z_min: 0    # [m] Lowest height of the filled part of the vessel (particles lie wholly above); [-100, 100]; when dem.insertion.fill.region = vessel
        # z_max: 0.1  # [m] Highest height of the filled part of the vessel (particles lie wholly below); [-100, 100]; when dem.insertion.fill.region = vessel
      # target: mass         # What is inserted: mass = particles until their total mass reaches dem.insertion.fill.mass (within one particle); count = dem.insertion.fill.count particles; one of: mass, count; when dem.insertion.model = fill
      # mass: 0.01           # [kg] Total particle mass to insert; (0, 10000]; when dem.insertion.fill.target = mass
      # count: 100           # Number of particles to insert; [1, 1000000000]; when dem.insertion.fill.target = count
      # max_attempts: 20000  # Random positions tried per particle before the region is declared full; [1, 1000000000]; when dem.insertion.model = fill
    # size:
      # model: monodisperse  # Diameter distribution: monodisperse = dem.particle.diameter; mixture = discrete components by mass fraction; normal / lognormal = by number, with mean, std and truncation [min, max]; table = size classes (diameter, mass fraction); one of: monodisperse, mixture, normal, lognormal, table; when dem.insertion.model = fill
      # mixture:
        # diameters: "1.749e-3, 2.665e-3"  # Component diameters, m, comma-separated; when dem.insertion.size.model = mixture
        # mass_fractions: "0.5, 0.5"       # Mass fraction of each component, comma-separated (normalised to sum 1); when dem.insertion.size.model = mixture
      # table:
        # diameters: "1.6e-3, 1.75e-3, 1.9e-3"  # Class diameters, m, comma-separated; when dem.insertion.size.model = table
        # mass_fractions: "0.25, 0.5, 0.25"     # Mass fraction of each class, comma-separated (normalised to sum 1); when dem.insertion.size.model = table
      # normal:
        # mean: 0.00175  # [m] Number-mean diameter; (0, 0.1]; when dem.insertion.size.model = normal
        # std: 0.0001    # [m] Standard deviation of the diameter (by number); [0, 0.1]; when dem.insertion.size.model = normal
        # min: 0.001     # [m] Truncation: smallest diameter drawn; (0, 0.1]; when dem.insertion.size.model = normal
        # max: 0.003     # [m] Truncation: largest diameter drawn; [0, 0.1]; when dem.insertion.size.model = normal
      # lognormal:
        # mean: 0.00175  # [m] Number-mean diameter; (0, 0.1]; when dem.insertion.size.model = lognormal
        # std: 0.0001    # [m] Standard deviation of the diameter (by number); [0, 0.1]; when dem.insertion.size.model = lognormal
        # min: 0.001     # [m] Truncation: smallest diameter drawn; (0, 0.1]; when dem.insertion.size.model = lognormal
        # max: 0.003     # [m] Truncation: largest diameter drawn; [0, 0.1]; when dem.insertion.size.model = lognormal
    bed_file:
      path: beds/large-75-seed-2015/step-2/dem_state.h5  # Initial bed: a dem_state.h5 (complete state of a standalone run: spin, forces and contact springs too, so it continues without a jolt) or a particles.h5 whose last frame gives id, position, velocity, diameter (density from dem.particle.density, no spin, relaxed springs); when dem.insertion.model = bed_file
      keep_time: false                                   # dem-node --standalone restart: true starts at the time and step of the dem_state.h5 (run.end_time is then the end of the whole run, the output continues its step numbers, moving walls their phase), on any number of MPI ranks; false starts a new run at t = 0 from it. Needs a state file; a coupled run refuses it (wurster run --restart continues a coupled run); when dem.insertion.model = bed_file
    # lattice:
      # count: [1, 1, 1]                # Particles along x, y, z; >= 1; when dem.insertion.model = lattice
      # origin: [0, 0, 0.1]             # [m] Centre of the first particle of the lattice; [-100, 100]; when dem.insertion.model = lattice
      # spacing: [0.005, 0.005, 0.005]  # [m] Centre-to-centre spacing along x, y, z; [-100, 100]; when dem.insertion.model = lattice
    velocity: [0, 0, 0]  # [m/s] Initial velocity of every particle; [-1000, 1000]
  particle:
    diameter: 0.001749       # [m] Particle diameter; (0, 0.1]
    density: 1500            # [kg/m3] Particle (pellet) density; (0, 10000000000]
    youngs_modulus: 5000000  # [Pa] Young's modulus of the pellets (lowered from ~1e9 for a longer time step); (0, 1200000000000]
    poisson_ratio: 0.3       # Poisson's ratio of the pellets; [0, 0.5]
  floor:
    enabled: false    # Rigid horizontal plane wall (the floor)
    z: 0              # [m] Height of the floor plane; [-100, 100]
    restitution: 0.6  # Alias of dem.contact.particle_wall.restitution (kept for older configs), e in (0, 1]; (0, 1]
    oscillation:
      amplitude: 0   # [m] Vertical oscillation of the floor, z(t) = dem.floor.z + A sin(2 pi f t) at the run time t (a vibrating floor); 0 = fixed; [0, 100]
      frequency: 50  # [Hz] Frequency f of the floor oscillation (used when the amplitude is > 0); (0, 100000]
  contact:
    normal: hertz        # Normal elastic force; hertz = Hertz F = 4/3 E* sqrt(R*) delta^3/2 (docs/models/contact.md, normal models); linear = Linear spring F = k_n delta (Cundall & Strack 1979), k_n given; one of: hertz, linear
    damping: tsuji       # Normal and tangential dissipation from e; tsuji = Tsuji et al. 1992, eta = alpha(e) sqrt(m* K) delta^1/4 (docs/models/contact.md, damping); hertz only; linear_viscous = Constant eta = 2 |ln e| sqrt(m* k_n) / sqrt(ln^2 e + pi^2), exact e for a linear spring-dashpot; linear only; none = No dissipation (elastic contacts, e = 1); one of: tsuji, linear_viscous, none
    tangential: history  # Tangential (friction) force; history = Tangential spring with history, tangent-plane projection and Coulomb limit (docs/models/contact.md, tangential model); none = Frictionless contacts; one of: history, none
    rolling: cdt         # Rolling resistance torque; none = No rolling resistance; cdt = Constant directional torque mu_r R* |F_n| (docs/models/contact.md, rolling resistance, model A); epsd = Elastic-plastic spring-dashpot (Ai et al. 2011, Powder Technol. 206:269, model C without the viscous term): k_r = 2.25 k_n (mu_r R*)^2, |M| <= mu_r R* |F_n|; one of: none, cdt, epsd
    # linear:
      # stiffness: 1000                       # [N/m] Normal spring constant k_n of the linear model; (0, 1000000000000]; when dem.contact.normal = linear
      # tangential_ratio: 0.2857142857142857  # k_t / k_n of the linear model (2/7: equal normal and tangential periods for solid spheres); >= 0; when dem.contact.normal = linear
    particle_particle:
      restitution: 0.85       # Coefficient of restitution between two pellets, e in (0, 1]; (0, 1]
      friction: 0.38          # Sliding friction coefficient mu_s between two pellets; >= 0
      rolling_friction: 0.45  # Rolling friction coefficient mu_r between two pellets (used by rolling cdt and epsd); >= 0
    particle_wall:
      restitution: 0.6        # Coefficient of restitution between a pellet and a wall, e in (0, 1]; (0, 1]
      friction: 0.6           # Sliding friction coefficient mu_s between a pellet and a wall; >= 0
      rolling_friction: 0.45  # Rolling friction coefficient mu_r between a pellet and a wall (used by rolling cdt and epsd); >= 0
  wall:
    model: rigid  # Wall material: rigid = infinitely stiff (drops out of E*), elastic = the modulus and Poisson ratio below; one of: rigid, elastic
    # elastic:
      # youngs_modulus: 10000000  # [Pa] Young's modulus of the walls; (0, 1200000000000]; when dem.wall.model = elastic
      # poisson_ratio: 0.3        # Poisson's ratio of the walls; [0, 0.5]; when dem.wall.model = elastic
  box:
    enabled: false            # Four rigid vertical side walls at x and y = dem.box.lower/upper (a box on the floor)
    lower: [-0.05, -0.05, 0]  # [m] Lower corner of the box (z unused); [-100, 100]
    upper: [0.05, 0.05, 0]    # [m] Upper corner of the box (z unused); [-100, 100]
  cylinder:
    enabled: false     # Rigid vertical cylinder wall of radius dem.cylinder.radius about the vertical axis through dem.cylinder.center, particles inside (a cylinder on the floor)
    radius: 0.057      # [m] Radius of the cylinder wall (0.057: the STREA-1 bottom diameter of 114 mm); (0, 100]
    center: [0, 0, 0]  # [m] A point on the cylinder's vertical axis (z unused); [-100, 100]
  neighbor:
    skin: 0.0005              # [m] Verlet skin: pairs closer than R_i + R_j + skin are listed; the list is rebuilt when a particle moved more than skin/2; [0, 100]
    skin_model: per_particle  # Verlet skin: 'uniform' (every particle half skin dem.neighbor.skin/2) or 'per_particle' (at each list build particle i gets the half skin h_i = clamp(|v_i| steps dt, skin/2, max_half_skin); pairs closer than R_i + R_j + h_i + h_j are listed and the list is rebuilt when a particle moved more than its h_i: fewer builds when a few particles are fast; the same contacts and forces, docs/performance.md); one of: uniform, per_particle
    per_particle:
      steps: 50                # per_particle skins: DEM steps a particle at its build speed keeps the list (T in h_i = |v_i| T dt); (0, 1000000000]
      max_half_skin: 0.001375  # [m] per_particle skins: the largest half skin h_i (at least dem.neighbor.skin/2); a fast particle searches its neighbours within R + h_i + R_max + h_max; [0, 100]
      min_fraction: 0.5        # per_particle skins: the smallest half skin h_i as a fraction of dem.neighbor.skin/2 (1: skin/2); (0, 1]
      speed: relative          # per_particle skins: the speed u_i of h_i = clamp(u_i steps dt, ...): 'own' (|v_i|) or 'relative' (also at least |v_i - v_j| for each partner j of the last list: a slow particle beside a fast one, which a collision may set moving, gets a wider skin; fewer builds, docs/performance.md). With dem.ranks > 1 'relative' acts as 'own'; one of: own, relative
    sort_interval: 20         # Reorder the particles by neighbour cell every this many neighbour-list builds (0 = never): neighbours close in memory, faster for beds inserted or mixed in random order; changes only the storage order of the output and the summation order of the forces; [0, 1000000000]
  write_state: true    # dem-node --standalone: write the complete final state (dem_state.h5: spin, forces, contact springs) next to particles.h5, for beds and restarts
  threads: 0           # Threads of the DEM force loop (0 = all cores); results do not depend on it; [0, 4096]
  ranks: 1             # Processes (MPI ranks) the coupled DEM is divided over: `wurster run` starts dem-node with `mpirun -np N` when N > 1 (on this host, or on the hosts of run.hostfile), each rank owning the particles of one slab and exchanging them with the coupler itself (docs/parallel-dem.md). Results equal one rank's with dem.neighbor.sort_interval 0, which ranks set. Without dem.threads each rank gets the cores divided by N. dem-node --standalone takes mpirun's count instead; [1, 4096]
  max_impact_speed: 5  # [m/s] Largest relative impact speed expected, for the Hertz contact-time check of the DEM step (docs/models/contact.md, time step); (0, 1000]
  backend: native      # DEM engine of the dem role: native = Wurster's own DEM (every dem.* key); liggghts = LIGGGHTS 3.8 as a library (Debian libliggghts-dev) behind the same protocol, the same keys where the models coincide and a refusal naming the key where LIGGGHTS has no equivalent (docs/dem-backends.md); one of: native, liggghts
  # liggghts:
    # mesh_tolerance: 2e-06  # [m] liggghts: largest distance of the vessel's STL mesh (fix mesh/surface) from the analytic walls; with 2e-5 m a settled bed was squeezed by the mesh lying inside the curved walls (dem-node/bench/run-coater-liggghts.sh, STL_TOL); (0, 0.001]; when dem.backend = liggghts
    # mesh_max_edge: 0.04    # [m] liggghts: largest triangle edge of the vessel's STL mesh (0: one row of triangles per wall part, which LIGGGHTS refuses for the STREA-1 cone); 4 cm was the fastest of 2, 4 and 8 cm in the coater benchmark; [0, 10]; when dem.backend = liggghts
cfd:
  backend: fv    # Gas solver backend: prescribed = analytic gas field, no solve: uniform velocity, or laminar Hagen-Poiseuille pipe flow u_z = 2 U (1 - r^2/R^2), keys cfd.prescribed.* (cfd-node/include/wurster/cfd/backend.hpp); fv = finite-volume solver of the volume-averaged gas equations on the coupling grid, keys cfd.fv.* (docs/models/gas.md); one of: prescribed, fv
  # prescribed:
    # profile: uniform     # Prescribed velocity: uniform, or laminar pipe flow along z around x = y = 0; one of: uniform, pipe_poiseuille; when cfd.backend = prescribed
    # velocity: [0, 0, 0]  # [m/s] Gas velocity of the uniform profile; [-1000, 1000]; when cfd.backend = prescribed
    # mean_velocity: 1     # [m/s] Mean axial velocity of the pipe_poiseuille profile (centre: twice this); [-1000, 1000]; when cfd.backend = prescribed
    # pipe_radius: 0.025   # [m] Pipe radius of the pipe_poiseuille profile; [0, 100]; when cfd.backend = prescribed
    # temperature: 293.15  # [K] Gas temperature; [150, 1000]; when cfd.backend = prescribed
    # vapour_fraction: 0   # Vapour mass fraction of the gas; [0, 1]; when cfd.backend = prescribed
  fv:
    courant: 0.5                        # Courant limit of a substep, sum over x y z of |u| dt / h; (0, 1]; when cfd.backend = fv
    diffusion_number: 0.05              # Limit of nu dt / h_min^2 per substep (explicit viscous stress; stable below about 0.08); (0, 0.08]; when cfd.backend = fv
    convection: limited                 # Momentum convection: limited = upwind-biased van Leer TVD, central = 2nd-order central (for resolved laminar flow); one of: limited, central; when cfd.backend = fv
    pressure_preconditioner: multigrid  # Preconditioner of the conjugate-gradient pressure solver: multigrid = one geometric V-cycle (blocked faces kept on every level), jacobi / incomplete_cholesky = Eigen's (slower: cfd-node/README.md); one of: multigrid, jacobi, incomplete_cholesky; when cfd.backend = fv
    pressure_solver: cg                 # Pressure solver: cg = the fv kernel's conjugate gradients (preconditioner cfd.fv.pressure_preconditioner), hypre = hypre's Struct PCG with a PFMG V-cycle, the grid cut into z-slabs over the MPI ranks; a run under mpirun on several ranks always uses hypre (docs/parallel-cfd.md); one of: cg, hypre; when cfd.backend = fv
    drag_face_weighting: flux           # Interphase drag on the staggered grid: flux = a cell's gas velocity is its mean face flux over its own gas fraction and the faces take beta eps_f / eps_cell (true interstitial velocity under a bed surface; exact third law); arithmetic = plain means of face velocities and cell beta (same where eps is uniform); one of: flux, arithmetic; when cfd.backend = fv
    threads: 0                          # Threads of the fv momentum, pressure and scalar loops (0 = all cores); results are bitwise the same for any count; [0, 1024]; when cfd.backend = fv
    thread_poll: 5e-05                  # [s] How long an idle fv thread polls for the next loop before it sleeps (adapts down where polling keeps failing; 0 = sleep at once, best on a shared, loaded machine; try 5e-5 on a quiet one: docs/performance.md); timing only, results are bitwise the same; [0, 0.001]; when cfd.backend = fv
    pressure_tolerance: 1e-08           # Pressure-solver residual relative to the face-flux norm; (0, 0.01]; when cfd.backend = fv
    pressure_max_iterations: 2000       # Iteration cap of the pressure solver; >= 1; when cfd.backend = fv
    temperature: 293.15                 # [K] Initial gas temperature (uniform); transported from there when cfd.fv.transport_scalars; [150, 1000]; when cfd.backend = fv
    vapour_fraction: 0                  # Initial vapour mass fraction of the gas (uniform), kg vapour / kg gas; [0, 1]; when cfd.backend = fv
    transport_scalars: false            # Transport gas temperature and vapour fraction (convection, diffusion, the heat_source / vapour_source of the coupler); false: held at their initial values; when cfd.backend = fv
    inlet_temperature: 293.15           # [K] Temperature of the gas entering at every inlet; [150, 1000]; when cfd.backend = fv
    inlet_vapour_fraction: 0            # Vapour mass fraction of the gas entering at every inlet (humidity); [0, 1]; when cfd.backend = fv
    vapour_diffusivity: 2.6e-05         # [m2/s] Binary diffusivity D_AB of the vapour in the gas (water in air at 298 K: 0.26 cm2/s, Cussler, Diffusion, table 5.1-1); [0, 0.01]; when cfd.backend = fv
    vessel_radius: 0                    # [m] Cells whose centre lies further than this from the axis x = y = 0 are solid (0: no vessel wall inside the grid box); [0, 100]; when cfd.backend = fv
    tube:
      radius: 0  # [m] Radius of the zero-thickness Wurster tube wall around x = y = 0 (0: no tube); [0, 100]; when cfd.backend = fv
      z0: 0.015  # [m] Lower edge of the tube (partition gap above z = 0); [-100, 100]; when cfd.backend = fv
      z1: 0.165  # [m] Upper edge of the tube; [-100, 100]; when cfd.backend = fv
    distributor:
      enabled: true                # Inlets from the vessel's distributor (geometry.vessel strea1 / lab_cc): nozzle, open central base D_i..D_b, orifice ring D_b..D_c (on the sloped bowl: the tops of its blocked-cell staircase); inlet_1..3 must then be unused; when cfd.backend = fv
      fluidization_flow: 80.3      # [m3/h] Fluidization air through the distributor (STREA-1 run 2: 73.3); [0, 100000]; when cfd.backend = fv
      central_fraction: 0.582      # Fraction of the fluidization air entering through the open central base (single-phase estimate 0.529-0.635, docs/cases.md, Geometry); with split computed, the share the run starts from; [0, 1]; when cfd.backend = fv
      atomization_flow: 4.32       # [m3/h] Atomization air through the nozzle orifice D_n at the centre (STREA-1 run 2: 3.50); [0, 100000]; when cfd.backend = fv
      open_area_fraction: 0.04     # Open-area fraction of the orifice ring (~4 %): its loss (ring_loss) sets the computed split and is reported with an imposed one (the orifices are far below the cell size, so the ring enters as a uniform superficial velocity); [0, 1]; when cfd.backend = fv
      split: imposed               # How the fluidization air divides between the central base and the orifice ring: imposed = central_fraction; computed = from a common plenum under both, each part's loss (ring_loss, central_loss_coefficient, the screen with placement plenum) solved every coupling step against the gas pressure above it (docs/models/distributor.md); one of: imposed, computed; when cfd.backend = fv
      ring_loss: perforated_plate  # Loss of the orifice ring in the computed split, per approach velocity over the ring's true area: perforated_plate = Blevins (1984) thick plate K = [0.5 (1 - a) + (1 - a^2)] / a^2; orifice = Kunii & Levenspiel (1991) ch. 3, K = 1 / (C_d^2 a^2) (a = open_area_fraction); one of: perforated_plate, orifice; when cfd.backend = fv
      discharge_coefficient: 0.6   # Discharge coefficient C_d of the ring's orifices (ring_loss orifice; about 0.6 for a thin plate, toward 0.8 for a plate thicker than the orifice diameter, Kunii & Levenspiel 1991 ch. 3); (0, 1]; when cfd.backend = fv
      central_loss_coefficient: 0  # Loss coefficient of the open central base itself per its approach velocity (computed split; 0 = fully open, the screen's loss comes on top with cfd.fv.screen.placement plenum); >= 0; when cfd.backend = fv
      relaxation_time: 0.01        # [s] Computed split: the inlet flows follow the plenum's solution with the weight min(1, coupling_dt / relaxation_time) per step (0: the solution whole each step, which oscillated in the fv tests); damps the feedback of the gas's inertia on the sampled pressures (0.01 s converged in the STREA-1 runs; estimated stable above about 4 ms there, docs/models/distributor.md); [0, 1000000]; when cfd.backend = fv
    nozzle:
      model: subgrid_jet       # Atomization air of the distributor's nozzle: inlet = a plain velocity inlet over the nozzle's bottom faces (true mass flow; on cells larger than D_n far too little momentum), subgrid_jet = the same faces plus a momentum source making the momentum flux rho Q U_J (U_J = Q / (pi D_n^2 / 4)) and the round jet's eddy viscosity in its cone (needs cfd.fv.distributor.enabled); one of: inlet, subgrid_jet; when cfd.backend = fv
      spreading_rate: 0.094    # subgrid_jet: spreading rate S = d r_1/2 / dx of the round jet, which sets its eddy viscosity nu_T = 0.1682 S U_J D_n (Hussein, Capp & George 1994: 0.094); [0.05, 0.2]; when cfd.backend = fv
      virtual_origin: 4        # subgrid_jet: virtual origin x0 of the far-field jet above the nozzle exit, in nozzle diameters (Hussein, Capp & George 1994: 4); the eddy viscosity starts where S (x - x0) reaches the radius of the nozzle's faces; [-20, 20]; when cfd.backend = fv
      region_half_widths: 2.5  # subgrid_jet: radius of the eddy-viscosity region in jet half-widths r_1/2 = S (x - x0) (at 2.5 the self-similar profile is down to 8 % of the centreline); [1, 5]; when cfd.backend = fv
      jet_length: 0            # [m] subgrid_jet: height of the eddy-viscosity region above the nozzle exit (0: up to the top of the grid); [0, 100]; when cfd.backend = fv
    screen:
      enabled: true             # Wire-mesh screen over the distributor as a porous zone: the first open cell layer above the distributor surface, momentum sink (K/dz) 1/2 rho |U| U (docs/models/distributor.md, wire-mesh screen); when cfd.backend = fv
      open_area_fraction: 0.36  # Open-area fraction (porosity) of the screen; [0.05, 0.8]; when cfd.backend = fv
      aperture: 0.00025         # [m] Aperture width of the screen (Re length); [0, 100]; when cfd.backend = fv
      model: blevins            # Screen loss K(a, Re), Re = aperture U rho / (a mu): blevins = Blevins (1984) round-wire screens, K = beta(Re) (1 - a^2) / a^2; perry = Perry's orifice form K = (1 - a^2) / (C^2 a^2) with the reference study's C = 0.1 sqrt(Re) (docs/models/distributor.md); one of: blevins, perry; when cfd.backend = fv
      placement: grid           # Where the screen's loss acts: grid = a porous zone in the first open cell layer above the distributor; plenum = in each part's loss of the computed split (cfd.fv.distributor.split computed), 1D through the screen over that part; one of: grid, plenum; when cfd.backend = fv
    ramp:
      up_time: 0         # [s] Inlet ramp: every inlet's flow rises linearly from start_fraction to its flow_rate over this time (0: no ramp, constant flow); [0, 1000000]; when cfd.backend = fv
      hold_time: 0       # [s] Inlet ramp: time held at full flow; [0, 1000000]; when cfd.backend = fv
      down_time: 0       # [s] Inlet ramp: time to fall back to start_fraction after the hold (0: stay at full flow); [0, 1000000]; when cfd.backend = fv
      start_fraction: 0  # Inlet ramp: flow at the start and after the ramp down, as a fraction of flow_rate; [0, 1]; when cfd.backend = fv
    inlet_1:
      flow_rate: 0      # [m3/h] Volumetric gas flow entering through this bottom-face region (0: unused); [0, 100000]; when cfd.backend = fv
      inner_radius: 0   # [m] Bottom-face cells whose centre is at least this far from the axis belong to it; [0, 100]; when cfd.backend = fv
      outer_radius: 10  # [m] ... and closer than this (the default covers the whole bottom face); a face already in a lower-numbered inlet stays there; [0, 100]; when cfd.backend = fv
    inlet_2:
      flow_rate: 0      # [m3/h] Volumetric gas flow entering through this bottom-face region (0: unused); [0, 100000]; when cfd.backend = fv
      inner_radius: 0   # [m] Bottom-face cells whose centre is at least this far from the axis belong to it; [0, 100]; when cfd.backend = fv
      outer_radius: 10  # [m] ... and closer than this (the default covers the whole bottom face); a face already in a lower-numbered inlet stays there; [0, 100]; when cfd.backend = fv
    inlet_3:
      flow_rate: 0      # [m3/h] Volumetric gas flow entering through this bottom-face region (0: unused); [0, 100000]; when cfd.backend = fv
      inner_radius: 0   # [m] Bottom-face cells whose centre is at least this far from the axis belong to it; [0, 100]; when cfd.backend = fv
      outer_radius: 10  # [m] ... and closer than this (the default covers the whole bottom face); a face already in a lower-numbered inlet stays there; [0, 100]; when cfd.backend = fv
  ranks: 1       # Processes (MPI ranks) the coupled gas solver runs on: `wurster run` starts cfd-node with `mpirun -np N` when N > 1 (on this host, or on the hosts of run.hostfile), each rank owning whole z-planes of the grid (grid.cells z / N, the first z mod N ranks one more) and exchanging their cells with the coupler itself; the pressure equation is then solved by hypre over the ranks. fv only, and at most grid.cells z ranks. Results agree with one rank to the pressure tolerance, not bitwise (docs/parallel-cfd.md). Without cfd.fv.threads each rank gets its part of the gas solver's cores. cfd-node --standalone takes mpirun's count instead; [1, 4096]
coupling:
  drag:
    model: gidaspow    # Drag law (`wurster-drag --list` lists them with their parameters); parameters in coupling.drag.<model>.*; one of: schiller_naumann, ergun, wen_yu, gidaspow, min, syamlal_obrien, di_felice, koch_hill, hill_koch_ladd, beetstra, tang
    # ergun:
      # sphericity: 1  # sphericity psi; d -> psi d in both terms ([CFDEM] GidaspowDrag 'phi', docs/models/gas.md, Wen-Yu U_mf); [0.1, 1]; when coupling.drag.model = ergun
    gidaspow:
      switch_gas_fraction: 0.8  # gas fraction at which Ergun hands over to Wen-Yu (MFiX/OF/CFDEM default 0.8); [0.4, 1]; when coupling.drag.model = gidaspow
      blend: 0                  # 0: sharp switch; 1: MFiX DRAG_GIDASPOW_BLEND arctan blend; [0, 1]; when coupling.drag.model = gidaspow
      sphericity: 1             # sphericity psi; d -> psi d in the Ergun branch only ([CFDEM] GidaspowDrag 'phi', docs/models/gas.md, Wen-Yu U_mf); [0.1, 1]; when coupling.drag.model = gidaspow
    # syamlal_obrien:
      # c1: 0.8   # B = c1 eps^1.28 for eps <= 0.85 (MFiX drag_c1); [0.01, 5]; when coupling.drag.model = syamlal_obrien
      # d1: 2.65  # B = eps^d1 for eps > 0.85 (MFiX drag_d1); [0.1, 20]; when coupling.drag.model = syamlal_obrien
    # di_felice:
      # cd_schiller_naumann: 0  # 0: Dallavalle C_D ([CFDEM] DiFeliceDrag); 1: Schiller-Naumann C_D ([MFiX] DRAG_DIFELICE); [0, 1]; when coupling.drag.model = di_felice
  mapping: pcm                    # Particle-to-grid mapping of solids volume and drag: pcm = the whole particle in the cell holding its centre; divided = equal-volume satellite points (the sub-cube centres of k^3 inside the sphere), each in its own cell; gaussian = a Gaussian kernel of standard deviation sigma over the cells within 3 sigma; one of: pcm, divided, gaussian
  # divided:
    # resolution: 5  # Sub-cubes per direction of the divided mapping (satellite points: those of k^3 inside the sphere); [2, 20]; when coupling.mapping = divided
  # gaussian:
    # sigma: 0.0035  # [m] Standard deviation of the Gaussian mapping kernel (about 2 particle diameters); [0, 100]; when coupling.mapping = gaussian
  interpolation: mapping          # Grid-to-particle interpolation of gas velocity and pressure gradient: trilinear between cell centres, or mapping = the particle's own mapping weights (then the momentum the gas loses equals what the particles gain, to round-off); one of: trilinear, mapping
  coarsening: [1, 1, 1]           # Fluid cells (grid.cells) per coupling cell in x, y, z: the coupling grid (particle mesh) is the fluid grid coarsened by these integer factors, each a divisor of its grid.cells entry; [1, 1, 1] = the fluid grid itself; >= 1
  coarse_weighting: uniform       # How a coupling cell's share of a particle is spread over its fluid cells: uniform = by volume, length_scale = by volume times a hat of one coupling-cell width around the particle; solid cells and cells across a wall get none; one of: uniform, length_scale
  drag_time_interpolation: false  # Interpolate the gas-to-particle force linearly over the DEM substeps, from its value at the start of the coupling step to the one with the gas extrapolated to the end (2 u(t) - u(t - dt)); false = held constant over the step
  feedback: two_way               # two_way = the gas feels the particles (gas fraction and drag sent to cfd-node); one_way = it does not (dilute limit; also measures a particle's self-induced gas velocity error against the two_way run); one of: two_way, one_way
  min_gas_fraction: 0             # If > 0, cell gas fractions below it are raised to it (and logged); 0 = never clamp and stop with an error if a cell overfills; [0, 0.99]
drying:
  enabled: false               # Start the drying-node and exchange heat with the particles
  model: lumped_heat           # Per-particle model: lumped_heat = pellet temperature from convective heat transfer, no liquid: dT/dt = h A (T_g - T) / (m c_p), h from Ranz-Marshall (1952) Nu = 2 + 0.6 Re^1/2 Pr^1/3 (docs/models/drying.md); film = spray wetting, two-stage film drying and coating growth, keys drying.film.*, drying.spray.*, drying.coating.* (docs/models/drying.md); one of: lumped_heat, film
  initial_temperature: 293.15  # [K] Initial pellet temperature; [150, 1000]
  heat_capacity: 1250          # [J/(kg K)] Pellet specific heat capacity (MCC, order of magnitude; not confirmed); [0, 20000]
  # film:
    # solvent: water               # Solvent of the sprayed solution and of the pellet film (property set of docs/models/drying.md, properties); one of: water, ethanol; when drying.model = film
    # transfer: gunn               # Nusselt and Sherwood correlation (Sh: Sc in place of Pr): gunn = Gunn (1978), Int. J. Heat Mass Transfer 21:467: Nu = (7 - 10 eps + 5 eps^2)(1 + 0.7 Re^0.2 Pr^1/3) + (1.33 - 2.4 eps + 1.2 eps^2) Re^0.7 Pr^1/3, uses the gas fraction (docs/models/drying.md, Gunn); ranz_marshall = Ranz and Marshall (1952), Chem. Eng. Prog. 48:141-146: Nu = 2 + c Re^1/2 Pr^1/3 (docs/models/drying.md, Ranz-Marshall); one of: gunn, ranz_marshall; when drying.model = film
    # ranz_marshall:
      # coefficient: 0.6  # Coefficient c of Nu = 2 + c Re^1/2 Pr^1/3 (0.6 classic; CFDEM allows up to 1.8); [0, 1.8]; when drying.film.transfer = ranz_marshall
    # pressure: 101325             # [Pa] Gas pressure for air density, vapour partial pressure and diffusivity; [1000, 10000000]; when drying.model = film
    # isotherm_k: 11.6             # Sorption isotherm a = 1 - exp(-k X^N) of the film polymer, X kg solvent per kg polymer: k (default HPMC-like order of magnitude, X = 0.06 at 50 % RH; not fitted); > 0; when drying.model = film
    # isotherm_n: 1                # Sorption isotherm exponent N (fit it); > 0; when drying.model = film
    # critical_activity: 0.99      # Isotherm activity above which the film holds free liquid (stage 1, saturated surface); below it stage 2, falling rate; [0, 1]; when drying.model = film
    # initial_liquid: 0            # [kg/kg] Solvent on each pellet at the start, per kg of dry core; [0, 1]; when drying.model = film
    # initial_coating: 0           # [kg/kg] Polymer (coating) on each pellet at the start, per kg of dry core; [0, 10]; when drying.model = film
    # polymer_density: 1300        # [kg/m3] Density of the dry film polymer, for the film thickness (HPMC ~1300; not confirmed); [0, 25000]; when drying.model = film
    # polymer_heat_capacity: 1500  # [J/(kg K)] Specific heat of the film polymer (order of magnitude; not confirmed); [0, 20000]; when drying.model = film
  # spray:
    # rate: 0                 # [g/min] Spray rate of solution (0: no spray); the LAB CC runs use 10-18 g/min; [0, 100000]; when drying.model = film
    # polymer_fraction: 0.06  # Polymer mass fraction of the sprayed solution (6 % HPMC or EC/HPC); [0, 1]; when drying.model = film
    # temperature: 293.15     # [K] Temperature of the solution arriving on a pellet; [150, 1000]; when drying.model = film
    # shielding: true         # Pellets nearer the nozzle on the same ray intercept first (angular-bin ray casting); false: each pellet gets flux x projected area; when drying.model = film
    # resolution: 400         # Ray-casting bins across the cone's diameter (bins ~ resolution^2 pi/4); [8, 4000]; when drying.model = film
  # coating:
    # size_threshold: 0  # [m] Size classes of coating.csv: 0 = one class per distinct pellet diameter; > 0 = two classes, smaller / not smaller than this diameter (docs/cases.md, LAB CC coating runs: the small/large threshold of the LAB CC mixtures lies between 2.0 and 2.5 mm); [0, 100]; when drying.model = film
geometry:
  vessel: strea1  # Vessel walls: none (only dem.floor), strea1 / lab_cc (the coaters of docs/cases.md, z = 0 at the distributor top), stl (a triangle mesh); one of: none, strea1, lab_cc, stl
  strea1:
    d_e: 0.25          # [m] D_e: diameter of the expansion chamber (top); (0, 100]; when geometry.vessel = strea1
    d_t: 0.05          # [m] D_t: external diameter of the Wurster tube; (0, 100]; when geometry.vessel = strea1
    d_c: 0.114         # [m] D_c: upper diameter of the distributor plate (bottom of the cone); (0, 100]; when geometry.vessel = strea1
    d_b: 0.052         # [m] D_b: external diameter of the flat base of the bowl distributor (bowl only); [0, 100]; when geometry.vessel = strea1
    d_i: 0.012         # [m] D_i: internal diameter of the base (central hole holding the nozzle); [0, 100]; when geometry.vessel = strea1
    d_n: 0.005         # [m] D_n: nozzle orifice diameter (LAB CC: not in the source, 5 mm assumed); [0, 100]; when geometry.vessel = strea1
    h_e: 0.16          # [m] H_e: height of the expansion chamber (cylinder on top of the cone); (0, 100]; when geometry.vessel = strea1
    h_c: 0.22          # [m] H_c: height of the truncated cone; (0, 100]; when geometry.vessel = strea1
    h_t: 0.15          # [m] H_t: Wurster tube length; (0, 100]; when geometry.vessel = strea1
    h_0: 0.02          # [m] H_0: height from the distributor base to the bottom of the cone (connection); [0, 100]; when geometry.vessel = strea1
    h_d: 0.017         # [m] H_d: height of the bowl distributor (its rim, at D_c; bowl only); [0, 100]; when geometry.vessel = strea1
    h_p: 0.015         # [m] H_p: partition gap, distributor to the tube's lower edge; (0, 100]; when geometry.vessel = strea1
    distributor: bowl  # Distributor: bowl (flat base D_i..D_b, sloped ring up to D_c at H_d) or flat (plate of diameter D_c at z = 0); one of: bowl, flat; when geometry.vessel = strea1
    tube_wall: 0.001   # [m] Wurster tube wall thickness (not in the source: 1 mm assumed); [0, 100]; when geometry.vessel = strea1
    closed_top: true   # Close the top of the expansion chamber with a wall (the outlet filter keeps the pellets in; for the gas it is the outlet); when geometry.vessel = strea1
  # lab_cc:
    # d_e: 0.25          # [m] D_e: diameter of the expansion chamber (top); (0, 100]; when geometry.vessel = lab_cc
    # d_t: 0.05          # [m] D_t: external diameter of the Wurster tube; (0, 100]; when geometry.vessel = lab_cc
    # d_c: 0.1           # [m] D_c: upper diameter of the distributor plate (bottom of the cone); (0, 100]; when geometry.vessel = lab_cc
    # d_b: 0             # [m] D_b: external diameter of the flat base of the bowl distributor (bowl only); [0, 100]; when geometry.vessel = lab_cc
    # d_i: 0.016         # [m] D_i: internal diameter of the base (central hole holding the nozzle); [0, 100]; when geometry.vessel = lab_cc
    # d_n: 0.005         # [m] D_n: nozzle orifice diameter (LAB CC: not in the source, 5 mm assumed); [0, 100]; when geometry.vessel = lab_cc
    # h_e: 0.73          # [m] H_e: height of the expansion chamber (cylinder on top of the cone); (0, 100]; when geometry.vessel = lab_cc
    # h_c: 0.33          # [m] H_c: height of the truncated cone; (0, 100]; when geometry.vessel = lab_cc
    # h_t: 0.06          # [m] H_t: Wurster tube length; (0, 100]; when geometry.vessel = lab_cc
    # h_0: 0             # [m] H_0: height from the distributor base to the bottom of the cone (connection); [0, 100]; when geometry.vessel = lab_cc
    # h_d: 0             # [m] H_d: height of the bowl distributor (its rim, at D_c; bowl only); [0, 100]; when geometry.vessel = lab_cc
    # h_p: 0.02          # [m] H_p: partition gap, distributor to the tube's lower edge; (0, 100]; when geometry.vessel = lab_cc
    # distributor: flat  # Distributor: bowl (flat base D_i..D_b, sloped ring up to D_c at H_d) or flat (plate of diameter D_c at z = 0); one of: bowl, flat; when geometry.vessel = lab_cc
    # tube_wall: 0.001   # [m] Wurster tube wall thickness (not in the source: 1 mm assumed); [0, 100]; when geometry.vessel = lab_cc
    # closed_top: true   # Close the top of the expansion chamber with a wall (the outlet filter keeps the pellets in; for the gas it is the outlet); when geometry.vessel = lab_cc
  spray_cone:
    nozzle: [0, 0, 0]  # [m] Nozzle position, the apex of the spray cone (centre of the distributor); [-100, 100]
    axis: [0, 0, 1]    # Spray direction (normalised on use; must not be zero)
    height: 0.045      # [m] L: height of the solid spray cone along its axis (docs/cases.md, Geometry); (0, 100]
    half_angle: 30     # [deg] theta: half-angle of the spray cone (docs/cases.md, Geometry); (0, 80]
  # stl:
    # file: ""  # STL file (binary or ASCII) of the vessel walls; relative to the working directory; when geometry.vessel = stl
    # scale: 1  # Factor from the file's units to m (0.001 for a mesh in mm); >= 0; when geometry.vessel = stl
