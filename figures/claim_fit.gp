# One measured claim: the state points with their 1σ error bars, the fitted power law over its
# window, and the theory's exponent through the middle of the data. Draws only.
#   gnuplot -e "data='F.tsv'; out='F.png'; ttl='...'; xl='...'; yl='...'; A=..; b=..; xc=..;
#               critical=0|1; bth=..; xm=..; ym=..; x1=..; x2=.." claim_fit.gp
# data columns: u (x, or |x − x_c| for critical fits), y, y_error
set terminal pngcairo size 900,650 enhanced font "DejaVu Sans,11"
set output out
set logscale xy
set grid
set key top left box opaque
set title ttl noenhanced
set xlabel xl noenhanced
set ylabel yl noenhanced
set xrange [x1/1.5:x2*1.5]
fit_line(u) = A * u**b
theory_line(u) = ym * (u/xm)**bth
set arrow 1 from x1, graph 0 to x1, graph 1 nohead dt 3 lc rgb "gray50"
set arrow 2 from x2, graph 0 to x2, graph 1 nohead dt 3 lc rgb "gray50"
plot data u 1:2:3 w yerrorbars pt 7 ps 1.3 lc rgb "black" t "measured (1σ block errors)", \
     [x1:x2] fit_line(x) w l lw 2 lc rgb "#d62728" t sprintf("fit: exponent %.3f", b), \
     theory_line(x) w l lw 2 dt 2 lc rgb "#1f77b4" t sprintf("theory: exponent %.3f", bth)
