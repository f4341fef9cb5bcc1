import sys, time, math, numpy as np
from vts_rl.optimal import solver as S
from vts_rl.optimal import stage_problem as sqp
from vts_rl.optimal.model import model_vector, front_loaded_pattern
from vts_rl.optimal.transcription import max_bearing_move_m
from vts_rl.baselines import find_batch
from vts_rl.layout import M_VMAX

def setup(ref, duration_s, rms_deg, seed=0, start="oracle", env_kwargs=None):
    env = S.make_env(ref, duration_s, 100.0, env_kwargs, None)
    batch = find_batch(env); env.reset(seed=seed)
    config = batch.config; p = config.params
    steps = int(round(duration_s * 100))
    model = model_vector(batch.plants[0], batch.mechs[0])
    refo = batch.references[0]
    q_d_all = refo.sample(np.arange(steps + 1) * config.period_s)[:, 0]
    s0 = batch.states[0].copy(); x0 = float(batch.xs[0])
    reach = batch.mechs[0][M_VMAX] * config.dt_sub_s
    dx_max = max_bearing_move_m(config.n_substeps, config.dt_sub_s, batch.mechs[0][M_VMAX])
    states, xs, taus, dxs = S._baseline_start(start, ref, duration_s, 100.0, env_kwargs, None, "episode", seed, steps, refo, config)
    N=steps
    lo=np.full((N+1,8),-np.inf); hi=np.full((N+1,8),np.inf)
    for i,lim in ((0,config.max_link_angle_rad),(1,config.max_velocity_rad_per_s),(3,config.max_velocity_rad_per_s)):
        lo[:,i],hi[:,i]=-lim,lim
    lo[:,4],hi[:,4]=p.active_length_min_m,p.active_length_max_m
    lo[:-1,6],hi[:-1,6]=-p.torque_limit_nm,p.torque_limit_nm
    lo[:-1,7],hi[:-1,7]=-dx_max,dx_max
    fixed0=np.array([1,1,1,1,1,1],bool)
    z0=np.zeros((N+1,8)); z0[:,0:4]=states; z0[:,4]=xs; z0[:-1,6]=taus; z0[:-1,7]=dxs
    z0[:,0:4][0]=s0; z0[0,4]=x0
    rms=math.radians(rms_deg)
    err=(states[1:,0]-q_d_all[1:]); z0[1:,5]=np.cumsum(err**2)/(N*rms**2)
    prob=sqp.StageProblem(model=model,q_d=q_d_all[1:],lo=lo,hi=hi,fixed0=fixed0,rms_bound_rad=rms,
        n_sub=config.n_substeps,dt_sub_s=config.dt_sub_s,pattern=np.zeros((config.n_substeps,N)),uniform=True)
    return prob, z0, reach, dx_max
