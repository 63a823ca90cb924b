# Written by sph-report; run `gnuplot plots.gp` in this directory to redraw.
set terminal pngcairo noenhanced size 1500,480 font ',10'
set grid
set key top right font ',8'
set output 'error_vs_wall.png'
set multiplot layout 1,3
set logscale xy
set xlabel 'wall time (s)'
set title 'dam break: front vs Martin & Moyce'
set ylabel 'RMS of Z = x/a'
plot 'plotdata_dam_break_mueller2003_adaptive.dat' u 1:2 w lp pt 7 lc rgb '#1f77b4' t 'mueller2003, adaptive dt', 'plotdata_dam_break_mueller2003_adaptive.dat' u 1:2:3 w labels offset 0,1 font ',8' notitle, 'plotdata_dam_break_mueller2003_fixed.dat' u 1:2 w lp pt 5 lc rgb '#d62728' t 'mueller2003, fixed dt', 'plotdata_dam_break_mueller2003_fixed.dat' u 1:2:3 w labels offset 0,1 font ',8' notitle, 'plotdata_dam_break_dfsph_adaptive.dat' u 1:2 w lp pt 9 lc rgb '#ff7f0e' t 'dfsph, adaptive (CFL) dt', 'plotdata_dam_break_dfsph_adaptive.dat' u 1:2:3 w labels offset 0,1 font ',8' notitle, 'plotdata_dam_break_dfsph_fixed.dat' u 1:2 w lp pt 11 lc rgb '#8c564b' t 'dfsph, fixed dt', 'plotdata_dam_break_dfsph_fixed.dat' u 1:2:3 w labels offset 0,1 font ',8' notitle, '-' u 1:2 w p pt 6 ps 1.5 lc rgb '#2ca02c' t 'peer DFSPH 16k, 65k (quoted in issues 14, 6; not measured here)', '-' u 1:2 w p pt 4 ps 1.5 lc rgb '#9467bd' t 'peer WCSPH range (quoted in issue 6)'
11.9 0.093
85 0.10
e
0.5 0.34
48 0.24
e
set title 'still water: hydrostatic pressure'
set ylabel 'RMS(p - rho0 g (H-y)) / (rho0 g H)'
plot 'plotdata_still_water_mueller2003_adaptive.dat' u 1:2 w lp pt 7 lc rgb '#1f77b4' t 'mueller2003, adaptive dt', 'plotdata_still_water_mueller2003_adaptive.dat' u 1:2:3 w labels offset 0,1 font ',8' notitle, 'plotdata_still_water_mueller2003_fixed.dat' u 1:2 w lp pt 5 lc rgb '#d62728' t 'mueller2003, fixed dt', 'plotdata_still_water_mueller2003_fixed.dat' u 1:2:3 w labels offset 0,1 font ',8' notitle, 'plotdata_still_water_dfsph_adaptive.dat' u 1:2 w lp pt 9 lc rgb '#ff7f0e' t 'dfsph, adaptive (CFL) dt', 'plotdata_still_water_dfsph_adaptive.dat' u 1:2:3 w labels offset 0,1 font ',8' notitle, 'plotdata_still_water_dfsph_fixed.dat' u 1:2 w lp pt 11 lc rgb '#8c564b' t 'dfsph, fixed dt', 'plotdata_still_water_dfsph_fixed.dat' u 1:2:3 w labels offset 0,1 font ',8' notitle
set title 'droplet: l = 2 frequency'
set ylabel '|omega/omega_th - 1|'
plot 'plotdata_droplet_mueller2003_adaptive.dat' u 1:2 w lp pt 7 lc rgb '#1f77b4' t 'mueller2003, adaptive dt', 'plotdata_droplet_mueller2003_adaptive.dat' u 1:2:3 w labels offset 0,1 font ',8' notitle, 'plotdata_droplet_mueller2003_fixed.dat' u 1:2 w lp pt 5 lc rgb '#d62728' t 'mueller2003, fixed dt', 'plotdata_droplet_mueller2003_fixed.dat' u 1:2:3 w labels offset 0,1 font ',8' notitle, 'plotdata_droplet_dfsph_adaptive.dat' u 1:2 w lp pt 9 lc rgb '#ff7f0e' t 'dfsph, adaptive (CFL) dt', 'plotdata_droplet_dfsph_adaptive.dat' u 1:2:3 w labels offset 0,1 font ',8' notitle, 'plotdata_droplet_dfsph_fixed.dat' u 1:2 w lp pt 11 lc rgb '#8c564b' t 'dfsph, fixed dt', 'plotdata_droplet_dfsph_fixed.dat' u 1:2:3 w labels offset 0,1 font ',8' notitle
unset multiplot
unset logscale
set terminal pngcairo noenhanced size 900,560 font ',10'
set output 'dambreak_front.png'
set title 'dam break front Z(T), T = t sqrt(2g/a)'
set xlabel 'T'
set ylabel 'Z = x / a'
set key top left
set xrange [0:8]
set datafile separator ','
plot 'plotdata_martin_moyce.dat' u 1:2 w p pt 7 ps 1.3 lc rgb 'black' t 'Martin & Moyce 1952', 'dambreak_mueller2003_1000.csv' skip 1 u 1:2 w l lw 2 t 'mueller2003 1000 adaptive', 'dambreak_mueller2003_1000_fixed.csv' skip 1 u 1:2 w l lw 2 dt 2 t 'mueller2003 1000 fixed', 'dambreak_mueller2003_2000.csv' skip 1 u 1:2 w l lw 2 t 'mueller2003 2000 adaptive', 'dambreak_mueller2003_2000_fixed.csv' skip 1 u 1:2 w l lw 2 dt 2 t 'mueller2003 2000 fixed', 'dambreak_mueller2003_4000.csv' skip 1 u 1:2 w l lw 2 t 'mueller2003 4000 adaptive', 'dambreak_mueller2003_4000_fixed.csv' skip 1 u 1:2 w l lw 2 dt 2 t 'mueller2003 4000 fixed', 'dambreak_mueller2003_8000.csv' skip 1 u 1:2 w l lw 2 t 'mueller2003 8000 adaptive', 'dambreak_mueller2003_8000_fixed.csv' skip 1 u 1:2 w l lw 2 dt 2 t 'mueller2003 8000 fixed', 'dambreak_mueller2003_16000.csv' skip 1 u 1:2 w l lw 2 t 'mueller2003 16000 adaptive', 'dambreak_mueller2003_16000_fixed.csv' skip 1 u 1:2 w l lw 2 dt 2 t 'mueller2003 16000 fixed', 'dambreak_dfsph_1000.csv' skip 1 u 1:2 w l lw 2 t 'dfsph 1000 adaptive', 'dambreak_dfsph_1000_fixed.csv' skip 1 u 1:2 w l lw 2 dt 2 t 'dfsph 1000 fixed', 'dambreak_dfsph_2000.csv' skip 1 u 1:2 w l lw 2 t 'dfsph 2000 adaptive', 'dambreak_dfsph_4000.csv' skip 1 u 1:2 w l lw 2 t 'dfsph 4000 adaptive', 'dambreak_dfsph_8000.csv' skip 1 u 1:2 w l lw 2 t 'dfsph 8000 adaptive', 'dambreak_dfsph_16000.csv' skip 1 u 1:2 w l lw 2 t 'dfsph 16000 adaptive', 'dambreak_dfsph_32000.csv' skip 1 u 1:2 w l lw 2 t 'dfsph 32000 adaptive'
unset xrange
set datafile separator whitespace
set terminal pngcairo noenhanced size 1200,480 font ',10'
set output 'droplet_shape.png'
set multiplot layout 1,2
set datafile separator ','
set key top right font ',8'
set xlabel 't / T_theory'
set title 'droplet: quadrupole q(t) (a clean l = 2 mode is a sinusoid of period 1)'
set ylabel 'q = sum(2z^2 - x^2 - y^2) / sum(r^2)'
plot 'droplet_mueller2003_500.csv' skip 1 u 1:2 w l lw 2 t 'mueller2003 500 adaptive', 'droplet_mueller2003_500_fixed.csv' skip 1 u 1:2 w l lw 2 dt 2 t 'mueller2003 500 fixed', 'droplet_mueller2003_1000.csv' skip 1 u 1:2 w l lw 2 t 'mueller2003 1000 adaptive', 'droplet_mueller2003_1000_fixed.csv' skip 1 u 1:2 w l lw 2 dt 2 t 'mueller2003 1000 fixed', 'droplet_mueller2003_2000.csv' skip 1 u 1:2 w l lw 2 t 'mueller2003 2000 adaptive', 'droplet_mueller2003_2000_fixed.csv' skip 1 u 1:2 w l lw 2 dt 2 t 'mueller2003 2000 fixed', 'droplet_mueller2003_4000.csv' skip 1 u 1:2 w l lw 2 t 'mueller2003 4000 adaptive', 'droplet_mueller2003_4000_fixed.csv' skip 1 u 1:2 w l lw 2 dt 2 t 'mueller2003 4000 fixed', 'droplet_dfsph_500.csv' skip 1 u 1:2 w l lw 2 t 'dfsph 500 adaptive', 'droplet_dfsph_500_fixed.csv' skip 1 u 1:2 w l lw 2 dt 2 t 'dfsph 500 fixed', 'droplet_dfsph_1000.csv' skip 1 u 1:2 w l lw 2 t 'dfsph 1000 adaptive', 'droplet_dfsph_1000_fixed.csv' skip 1 u 1:2 w l lw 2 dt 2 t 'dfsph 1000 fixed', 'droplet_dfsph_2000.csv' skip 1 u 1:2 w l lw 2 t 'dfsph 2000 adaptive', 'droplet_dfsph_2000_fixed.csv' skip 1 u 1:2 w l lw 2 dt 2 t 'dfsph 2000 fixed', 'droplet_dfsph_4000.csv' skip 1 u 1:2 w l lw 2 t 'dfsph 4000 adaptive', 'droplet_dfsph_4000_fixed.csv' skip 1 u 1:2 w l lw 2 dt 2 t 'dfsph 4000 fixed'
set title 'droplet: kinetic energy / the l = 2 mode''s'
set logscale y
set ylabel 'E_kin / E_mode'
plot 'droplet_mueller2003_500.csv' skip 1 u 1:3 w l lw 2 t 'mueller2003 500 adaptive', 'droplet_mueller2003_500_fixed.csv' skip 1 u 1:3 w l lw 2 dt 2 t 'mueller2003 500 fixed', 'droplet_mueller2003_1000.csv' skip 1 u 1:3 w l lw 2 t 'mueller2003 1000 adaptive', 'droplet_mueller2003_1000_fixed.csv' skip 1 u 1:3 w l lw 2 dt 2 t 'mueller2003 1000 fixed', 'droplet_mueller2003_2000.csv' skip 1 u 1:3 w l lw 2 t 'mueller2003 2000 adaptive', 'droplet_mueller2003_2000_fixed.csv' skip 1 u 1:3 w l lw 2 dt 2 t 'mueller2003 2000 fixed', 'droplet_mueller2003_4000.csv' skip 1 u 1:3 w l lw 2 t 'mueller2003 4000 adaptive', 'droplet_mueller2003_4000_fixed.csv' skip 1 u 1:3 w l lw 2 dt 2 t 'mueller2003 4000 fixed', 'droplet_dfsph_500.csv' skip 1 u 1:3 w l lw 2 t 'dfsph 500 adaptive', 'droplet_dfsph_500_fixed.csv' skip 1 u 1:3 w l lw 2 dt 2 t 'dfsph 500 fixed', 'droplet_dfsph_1000.csv' skip 1 u 1:3 w l lw 2 t 'dfsph 1000 adaptive', 'droplet_dfsph_1000_fixed.csv' skip 1 u 1:3 w l lw 2 dt 2 t 'dfsph 1000 fixed', 'droplet_dfsph_2000.csv' skip 1 u 1:3 w l lw 2 t 'dfsph 2000 adaptive', 'droplet_dfsph_2000_fixed.csv' skip 1 u 1:3 w l lw 2 dt 2 t 'dfsph 2000 fixed', 'droplet_dfsph_4000.csv' skip 1 u 1:3 w l lw 2 t 'dfsph 4000 adaptive', 'droplet_dfsph_4000_fixed.csv' skip 1 u 1:3 w l lw 2 dt 2 t 'dfsph 4000 fixed'
unset logscale
unset multiplot
set datafile separator whitespace
set terminal pngcairo noenhanced size 700,500 font ',10'
set output 'dt_limits.png'
set title 'largest stable fixed dt'
set logscale xy
set xlabel 'k (m^2/s^2)'
set ylabel 'dt (s)'
set key top right
plot 'plotdata_dt_limits.dat' u 1:3 w lp pt 7 t 'largest stable (measured)', 'plotdata_dt_limits.dat' u 1:2 w l dt 2 t 'CFL 0.25 h / sqrt(k)'
