<material type="Spectral">
  <entry wavelength="350" value="0.5"/>
  <entry wavelength="800" value="0.5"/>
</material>
