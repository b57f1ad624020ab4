<material type="Dielectric">
  <entry wavelength="400" n="1.5" kappa="1.2"/>
  <entry wavelength="700" n="0.2" kappa="20"/>
</material>
