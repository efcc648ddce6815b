"""Matches the scans of carmen-radish-corrected/intel-corrected.log.gz to the same scans of
intel-lab-mrpt/intel_odom_scans.txt.gz (mean absolute range difference over the valid beams
< 1 cm) and writes the corrected poses of the matched scans, by MRPT scan index, to
crates/sensorkit/tests/data/intel_corrected_matched.txt. Run from the repository root with
numpy installed; the data sets are under /work/shared/data (or edit the paths)."""
import gzip, numpy as np
m=[];mi=[]
for l in gzip.open('/work/shared/data/intel-lab-mrpt/intel_odom_scans.txt.gz','rt'):
    if l.startswith('SCAN'):
        f=l.split(); n=int(f[10]); r=np.array(f[11:11+n],float); v=np.array(f[11+n:11+2*n],int)
        r[v==0]=np.nan; m.append(r); mi.append(int(f[1]))
M=np.array(m)
c=[];cp=[]
for l in gzip.open('/work/shared/data/carmen-radish-corrected/intel-corrected.log.gz','rt'):
    if l.startswith('FLASER'):
        f=l.split(); n=int(f[1]); r=np.array(f[2:2+n],float); pose=list(map(float,f[2+n:5+n])); c.append(r); cp.append(pose)
C=np.array(c)
print(M.shape,C.shape)
best=[]
for k in range(len(C)):
    d=np.nanmean(np.abs(M-C[k][None,:]),axis=1)
    j=np.nanargmin(d); best.append((k,j,d[j]))
ds=np.array([b[2] for b in best])
print('median best diff',np.median(ds),'frac<0.01',np.mean(ds<0.01),'frac<0.02',np.mean(ds<0.02))
js=[b[1] for b in best if b[2]<0.01]
print('span', js[0], js[-1], len(js))
with open('crates/sensorkit/tests/data/intel_corrected_matched.txt','w') as o:
    o.write('# MRPT intel_odom_scans scan index, and the pose of the same scan in carmen-radish-corrected/intel-corrected.log.gz\n')
    o.write('# matched by the mean absolute range difference < 0.01 m over the valid beams (scripts/intel_corrected_match.py)\n')
    for k,j,d in best:
        if d<0.01:
            o.write('%d %.4f %.4f %.6f\n'%(j,*cp[k]))
