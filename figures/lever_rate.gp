# The General row d L/d gamma ~ -L^3 (Eq. (20)): -dL/dgamma of collision-free segments against
# L, one series per state point (blocks of the data file), and the theory slope 3 through the
# middle of the data. Draws only.
#   gnuplot -e "data='F.tsv'; out='F.png'; ttl='...'; n=3; xm=..; ym=..; x1=..; x2=..; names='a b c'" lever_rate.gp
# data blocks (separated by two blank lines): lever, minus_dlever_dstrain, error, count
set terminal pngcairo size 900,650 enhanced font "DejaVu Sans,11"
set output out
set logscale xy
set grid
set key top left box opaque
set title ttl noenhanced
set xlabel "L (rms non-affine velocity / (rate <d>))" noenhanced
set ylabel "-dL/dgamma between collisions" noenhanced
set xrange [x1/1.3:x2*1.3]
theory_line(u) = ym * (u/xm)**3
plot for [k=0:n-1] data index k u 1:2:3 w yerrorbars pt 7 ps 1.1 t word(names, k+1), \
     theory_line(x) w l lw 2 dt 2 lc rgb "#1f77b4" t "theory: slope 3"
